#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "tests/trainer/test_dirs.h"
#include "tests/trainer/tiny_model.h"
#include "trainer/checkpoint.h"
#include "trainer/encoder.h"
#include "trainer/figures.h"
#include "trainer/loss_curve.h"
#include "trainer/train_draw.h"

namespace langground::trainer {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;
using testing::tiny_config;

TrainDrawOptions tiny_options(const std::string& data, const std::string& out, const std::string& kind = "draw") {
  TrainDrawOptions o;
  o.data_dir = data;
  o.out_path = out;
  o.model = tiny_config(kind);
  o.beta = 2;
  o.batch = 4;
  o.lr = 1e-2;
  o.seed = 5;
  o.progress = false;
  return o;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// The error of rerunning `base`'s command with `change` applied (resume with other settings, or a
// bad value); "" if it ran.
std::string error_with(TrainDrawOptions base, const std::function<void(TrainDrawOptions&)>& change) {
  change(base);
  return error_of([&] { train_draw(base); });
}

void expect_same_parameters(LatentModel& a, LatentModel& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i)
    EXPECT_TRUE(at::equal(pa[i].value(), pb[i].value())) << pa[i].key();
}

class Training : public ::testing::TestWithParam<std::string> {};

TEST_P(Training, LossDecreasesOnATinyDataset) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 12);
  TrainDrawOptions o = tiny_options(tmp.path + "/d", tmp.path + "/m.pt", GetParam());
  o.epochs = 12;  // 3 steps per epoch
  const TrainDrawResult r = train_draw(o);
  EXPECT_EQ(r.epochs_done, 12);
  EXPECT_EQ(r.steps, 36);
  const auto rows = read_loss_csv(loss_csv_path(o.out_path));
  ASSERT_EQ(rows.size(), 12u);
  EXPECT_LT(rows.back().loss, 0.8 * rows.front().loss)
      << "first " << rows.front().loss << " last " << rows.back().loss;
  EXPECT_TRUE(fs::exists(loss_png_path(o.out_path)));
}
INSTANTIATE_TEST_SUITE_P(Models, Training, ::testing::Values("draw", "vae"));

TEST(Checkpoint, SaveLoadGivesTheSameOutputs) {
  TempDir tmp;
  torch::manual_seed(1);
  std::shared_ptr<LatentModel> m = make_model(tiny_config());
  TrainProgress p;
  p.epoch = 3;
  p.step = 17;
  p.beta = 20;
  p.data_checksum = "00ff";
  save_checkpoint(tmp.path + "/c.pt", *m, nullptr, p);
  const Checkpoint ck = load_checkpoint(tmp.path + "/c.pt");
  EXPECT_EQ(ck.progress.epoch, 3);
  EXPECT_EQ(ck.progress.step, 17);
  EXPECT_EQ(ck.progress.beta, 20);
  EXPECT_EQ(ck.progress.data_checksum, "00ff");
  EXPECT_FALSE(ck.has_optimizer);
  EXPECT_EQ(ck.model->config().to_json(), tiny_config().to_json());
  expect_same_parameters(*m, *ck.model);
  std::vector<uint8_t> f = testing::synthetic_frame(2);
  const at::Tensor u8 = torch::from_blob(f.data(), {1, 3, 16, 16}, at::kByte).repeat({2, 1, 1, 1});
  const at::Tensor x = u8.to(at::kFloat) / 255;
  at::Tensor want;
  {
    c10::InferenceMode g;
    want = m->encode_means(x);
  }
  const Encoder enc(tmp.path + "/c.pt");
  EXPECT_EQ(enc.latent_dim(), 12);
  EXPECT_TRUE(at::equal(enc.encode(x), want));
  EXPECT_TRUE(at::allclose(enc.encode(u8), want, 1e-6, 1e-6));
  EXPECT_THROW(enc.encode(at::zeros({1, 3, 8, 8})), c10::Error);
}

TEST(Checkpoint, ResumedTrainingIsIdenticalToUninterrupted) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 10);  // 3 steps per epoch, the last partial
  TrainDrawOptions straight = tiny_options(tmp.path + "/d", tmp.path + "/a.pt");
  straight.epochs = 3;
  train_draw(straight);
  TrainDrawOptions split = tiny_options(tmp.path + "/d", tmp.path + "/b.pt");
  split.epochs = 1;
  EXPECT_EQ(train_draw(split).epochs_run, 1);
  split.epochs = 3;  // the same command with more epochs continues from the checkpoint
  const TrainDrawResult r = train_draw(split);
  EXPECT_EQ(r.epochs_run, 2);
  EXPECT_EQ(r.epochs_done, 3);
  EXPECT_EQ(train_draw(split).epochs_run, 0);  // already done
  const Checkpoint a = load_checkpoint(straight.out_path), b = load_checkpoint(split.out_path);
  EXPECT_EQ(a.progress.step, 9);
  EXPECT_EQ(b.progress.step, 9);
  expect_same_parameters(*a.model, *b.model);
  const auto ra = read_loss_csv(loss_csv_path(straight.out_path));
  const auto rb = read_loss_csv(loss_csv_path(split.out_path));
  ASSERT_EQ(ra.size(), 3u);
  ASSERT_EQ(rb.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(ra[i].loss, rb[i].loss) << "epoch " << i + 1;
  // A resume with other settings is refused, naming them.
  TrainDrawOptions other = split;
  other.epochs = 4;
  other.beta = 50;
  const std::string msg = error_of([&] { train_draw(other); });
  EXPECT_NE(msg.find("beta"), std::string::npos) << msg;
  EXPECT_NE(msg.find("another --out"), std::string::npos) << msg;
}

TEST(TrainDraw, RampsRiseLinearlyThenHold) {
  EXPECT_DOUBLE_EQ(ramped(20, 0, 0), 20);  // no ramp
  EXPECT_DOUBLE_EQ(ramped(20, 4, 0), 5);
  EXPECT_DOUBLE_EQ(ramped(20, 4, 1), 10);
  EXPECT_DOUBLE_EQ(ramped(20, 4, 3), 20);
  EXPECT_DOUBLE_EQ(ramped(20, 4, 100), 20);
}

TEST(TrainDraw, CapacityTermPullsTheKlTowardItsTarget) {
  ModelOutput out;
  out.recon = torch::tensor({100.0f, 102.0f});  // per frame
  out.kl = torch::tensor({{1.0f, 2.0f}, {2.0f, 1.0f}}).requires_grad_(true);  // [B, steps]: KL 3 per frame
  const LossTerms plain = loss_terms(out, 20);
  EXPECT_NEAR(plain.loss.item<double>(), 101 + 20 * 3, 1e-4);
  const LossTerms below = loss_terms(out, 20, 10);  // KL under its target: the term pushes it up
  EXPECT_NEAR(below.loss.item<double>(), 101 + 20 * 7, 1e-4);
  EXPECT_NEAR(below.kl.item<double>(), 3, 1e-6);
  below.loss.backward();
  EXPECT_NEAR(out.kl.grad()[0][0].item<double>(), -20.0 / 2, 1e-5);  // -beta / batch
  out.kl.mutable_grad().zero_();
  loss_terms(out, 20, 1).loss.backward();  // over it: pushed down as by the plain term
  EXPECT_NEAR(out.kl.grad()[0][0].item<double>(), 20.0 / 2, 1e-5);
}

TEST(TrainDraw, CapacityKeepsALargeBetaFromEmptyingTheLatent) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 12);
  TrainDrawOptions plain = tiny_options(tmp.path + "/d", tmp.path + "/plain.pt");
  plain.beta = 50;
  plain.epochs = 10;
  train_draw(plain);
  TrainDrawOptions held = plain;
  held.out_path = tmp.path + "/held.pt";
  held.kl_capacity = 8;
  held.capacity_epochs = 4;
  train_draw(held);
  const double kl_plain = read_loss_csv(loss_csv_path(plain.out_path)).back().kl;
  const double kl_held = read_loss_csv(loss_csv_path(held.out_path)).back().kl;
  EXPECT_LT(kl_plain, 1.0) << "beta 50 without a target should press the KL toward 0";
  EXPECT_NEAR(kl_held, 8, 2.5) << "the target should hold the KL near 8 nats";
  EXPECT_DOUBLE_EQ(load_checkpoint(held.out_path).progress.kl_capacity, 8);
  // A resume with another target is refused, naming both.
  const std::string msg = error_with(held, [](TrainDrawOptions& o) {
    o.epochs = 11;
    o.kl_capacity = 4;
  });
  EXPECT_NE(msg.find("KL capacity 8 nats"), std::string::npos) << msg;
  EXPECT_NE(msg.find("KL capacity 4 nats"), std::string::npos) << msg;
  EXPECT_NE(error_with(plain, [&](TrainDrawOptions& o) {
              o.out_path = tmp.path + "/bad.pt";
              o.kl_capacity = -1;
            }).find("--kl-capacity"),
            std::string::npos);
}

TEST(TrainDraw, WarmupIsRecordedAndAResumeWithAnotherIsRefused) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 10);
  TrainDrawOptions o = tiny_options(tmp.path + "/d", tmp.path + "/w.pt");
  o.beta = 8;
  o.beta_warmup_epochs = 2;
  o.epochs = 1;
  train_draw(o);
  EXPECT_DOUBLE_EQ(load_checkpoint(o.out_path).progress.beta_warmup_epochs, 2);
  // During warm-up the KL term weighs less than beta: loss < recon + beta * kl.
  const auto rows = read_loss_csv(loss_csv_path(o.out_path));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_LT(rows[0].loss, rows[0].recon + 8 * rows[0].kl);
  const std::string msg = error_with(o, [](TrainDrawOptions& other) {
    other.epochs = 2;
    other.beta_warmup_epochs = 0;
  });
  EXPECT_NE(msg.find("warm-up"), std::string::npos) << msg;
  EXPECT_NE(error_with(o, [&](TrainDrawOptions& bad) {
              bad.out_path = tmp.path + "/bad.pt";
              bad.beta_warmup_epochs = -1;
            }).find("--beta-warmup"),
            std::string::npos);
}

TEST(TrainDraw, MakesTheCheckpointsFolderAndRefusesOneItCannotMakeBeforeTraining) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 8);
  TrainDrawOptions o = tiny_options(tmp.path + "/d", tmp.path + "/new/run/m.pt");
  o.epochs = 1;
  EXPECT_EQ(train_draw(o).epochs_done, 1);
  EXPECT_TRUE(fs::exists(o.out_path));
  std::ofstream(tmp.path + "/taken") << "a file, not a folder";
  const std::string msg = error_with(o, [&](TrainDrawOptions& bad) { bad.out_path = tmp.path + "/taken/m.pt"; });
  EXPECT_NE(msg.find(tmp.path + "/taken"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(loss_csv_path(tmp.path + "/taken/m.pt")));
}

TEST(Checkpoint, BadFilesGiveClearErrors) {
  TempDir tmp;
  EXPECT_NE(error_of([&] { load_checkpoint(tmp.path + "/missing.pt"); }).find("does not exist"),
            std::string::npos);
  std::ofstream(tmp.path + "/junk.pt") << "this is not a checkpoint";
  EXPECT_NE(error_of([&] { load_checkpoint(tmp.path + "/junk.pt"); }).find("not a readable checkpoint"),
            std::string::npos);
  torch::manual_seed(1);
  std::shared_ptr<LatentModel> m = make_model(tiny_config());
  save_checkpoint(tmp.path + "/good.pt", *m, nullptr, TrainProgress{});
  const auto size = fs::file_size(tmp.path + "/good.pt");
  fs::copy_file(tmp.path + "/good.pt", tmp.path + "/cut.pt");
  fs::resize_file(tmp.path + "/cut.pt", size / 2);
  const std::string cut = error_of([&] { load_checkpoint(tmp.path + "/cut.pt"); });
  EXPECT_NE(cut.find("cut.pt"), std::string::npos) << cut;
  EXPECT_FALSE(cut.empty());
  // A foreign archive (a bare module) is recognised as such.
  torch::nn::Linear lin(2, 2);
  torch::save(lin, tmp.path + "/foreign.pt");
  EXPECT_NE(error_of([&] { load_checkpoint(tmp.path + "/foreign.pt"); }).find("not a langground checkpoint"),
            std::string::npos);
  // Training data that does not exist.
  TrainDrawOptions o = tiny_options(tmp.path + "/nodata", tmp.path + "/x.pt");
  EXPECT_NE(error_of([&] { train_draw(o); }).find("nodata"), std::string::npos);
  // A missing folder for the checkpoint is made, but only once the data and settings are good:
  // a run refused for its data leaves nothing behind.
  o = tiny_options(tmp.path + "/nodata", tmp.path + "/no/dir/x.pt");
  EXPECT_NE(error_of([&] { train_draw(o); }).find("nodata"), std::string::npos);
  EXPECT_FALSE(fs::exists(tmp.path + "/no"));
}

TEST(Encode, DatasetToNpy) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 5);
  torch::manual_seed(2);
  std::shared_ptr<LatentModel> m = make_model(tiny_config());
  save_checkpoint(tmp.path + "/c.pt", *m, nullptr, TrainProgress{});
  EncodeOptions o{tmp.path + "/c.pt", tmp.path + "/d", tmp.path + "/z.npy", /*batch=*/2, false};
  EXPECT_EQ(encode_dataset(o), 5);
  std::ifstream in(tmp.path + "/z.npy", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  const size_t header = 10 + (uint8_t(bytes[8]) | (uint8_t(bytes[9]) << 8));
  EXPECT_EQ(header % 64, 0u);
  EXPECT_NE(bytes.find("'shape': (5, 12)"), std::string::npos);
  ASSERT_EQ(bytes.size(), header + 5 * 12 * sizeof(float));
  const Encoder enc(tmp.path + "/c.pt");
  DatasetReader data(tmp.path + "/d");
  const at::Tensor u8 = torch::from_blob(const_cast<uint8_t*>(data.frame(3)), {1, 3, 16, 16}, at::kByte);
  const at::Tensor want = enc.encode(u8);
  const at::Tensor got = torch::from_blob(&bytes[header + 3 * 12 * sizeof(float)], {1, 12}, at::kFloat);
  EXPECT_TRUE(at::allclose(got, want, 1e-6, 1e-6));
}

TEST(Figures, WritesReconstructionsAndTraversals) {
  TempDir tmp;
  testing::write_synthetic_dataset(tmp.path + "/d", 6);
  torch::manual_seed(3);
  save_checkpoint(tmp.path + "/draw.pt", *make_model(tiny_config()), nullptr, TrainProgress{});
  save_checkpoint(tmp.path + "/vae.pt", *make_model(tiny_config("vae")), nullptr, TrainProgress{});
  FiguresOptions o;
  o.checkpoint = tmp.path + "/draw.pt";
  o.vae_checkpoint = tmp.path + "/vae.pt";
  o.data_dir = tmp.path + "/d";
  o.out_dir = tmp.path + "/fig";
  o.frames = 3;
  o.sweep_values = 5;
  make_figures(o);
  for (const char* f : {"recon.png", "traversal_summary.png", "traversal_ranking.csv",
                        "traversals/dim_00.png", "traversals/dim_03.png"})
    EXPECT_TRUE(fs::exists(tmp.path + "/fig/" + f)) << f;
  std::ifstream csv(tmp.path + "/fig/traversal_ranking.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 4);  // header + one row per z dimension
}

int run_cli(const std::string& args) {
  const std::string cmd = std::string(LANGGROUND_TRAIN_BIN) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Cli, ExitStatuses) {
  EXPECT_EQ(run_cli("--help"), 0);
  EXPECT_EQ(run_cli("train-draw --help"), 0);
  EXPECT_EQ(run_cli("bench-draw --help"), 0);
  EXPECT_EQ(run_cli(""), 2);
  EXPECT_EQ(run_cli("no-such-command"), 2);
  EXPECT_EQ(run_cli("train-draw --data d --out o --bogus 1"), 2);
  EXPECT_EQ(run_cli("encode --ckpt c"), 2);
  EXPECT_EQ(run_cli("train-draw --data d --out o --epochs many"), 2);
  EXPECT_EQ(run_cli("train-draw --data /nonexistent/d --out /tmp/x.pt"), 1);
  // A frame size is the conv probe's; a latent probe is refused before it connects anywhere.
  EXPECT_EQ(run_cli("probe --encoder-ckpt /nonexistent/draw.pt --width 64"), 2);
  // Its --out is checked before it connects, too: a directory in its place, a file in its folder's.
  TempDir tmp;
  std::ofstream(tmp.path + "/file") << "not a folder";
  EXPECT_EQ(run_cli("probe --encoder-ckpt /nonexistent/draw.pt --out " + tmp.path), 2);
  EXPECT_EQ(run_cli("probe --encoder-ckpt /nonexistent/draw.pt --out " + tmp.path + "/file/probe.json"), 1);
  // The main job checks what its A3C stage reads before it makes its folder or collects a frame.
  EXPECT_EQ(run_cli("run --difficulty hrad --out /nonexistent/run"), 2);
  EXPECT_EQ(run_cli("run --update-order fifo --out /nonexistent/run"), 2);
  EXPECT_EQ(run_cli("run --living-reward nan --out /nonexistent/run"), 2);
  EXPECT_EQ(run_cli("run --policy-steps -5 --out /nonexistent/run"), 2);  // not the preset's, silently
  EXPECT_EQ(run_cli("run --beta 0 --out /nonexistent/run"), 2);
  // --lr is a number or "auto" (the encoder's default), read before anything connects.
  EXPECT_EQ(run_cli("train-policy --out /nonexistent/run --lr fast"), 2);
  EXPECT_EQ(run_cli("train-policy --out /nonexistent/run --envs-per-worker many"), 2);
  // 2^32 + 2: once narrowed to 2 workers.
  EXPECT_EQ(run_cli("train-policy --out /nonexistent/run --workers 4294967298"), 2);
}

}  // namespace
}  // namespace langground::trainer
