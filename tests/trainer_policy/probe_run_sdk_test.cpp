// The slot probe end to end through the client SDK: first frames from an embedded server (loopback
// only), a tiny frozen beta-DRAW latent, the fit and the three scores, and the JSON that
// `probe --out` writes from them.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <torch/torch.h>

#include "tests/trainer/embedded_client.h"
#include "tests/trainer/test_dirs.h"
#include "tests/trainer/tiny_model.h"
#include "trainer/checkpoint.h"
#include "trainer/latent_model.h"
#include "trainer/policy/probe_run.h"

namespace langground::trainer {
namespace {

std::string error_of(Client& client, const ProbeRunOptions& o) {
  try {
    run_slot_probe(client, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ProbeRun, ProbesATinyLatentThroughTheSdkAndWritesEveryCountAsJson) {
  testing::TempDir tmp;
  std::unique_ptr<Client> client = testing::connect_embedded_for_test();
  torch::manual_seed(5);
  const std::string ckpt = tmp.path + "/draw.pt";
  save_checkpoint(ckpt, *make_model(testing::tiny_config()), nullptr, TrainProgress{});
  ProbeRunOptions o;
  o.encoder_checkpoint = ckpt;
  o.fit_episodes = 12;
  o.heldout_episodes = 5;  // not a multiple of the envs: the last round is cut
  o.zsl_episodes = 6;
  o.envs = 4;
  o.probe.epochs = 2;
  o.probe.batch = 4;
  o.seed = 7;
  o.probe.seed = 7;
  const ProbeRunResult r = run_slot_probe(*client, o);
  EXPECT_EQ(r.slots, 5);  // Easy: five objects per layout
  EXPECT_EQ(r.frame_width, 16);
  EXPECT_EQ(r.frame_height, 16);
  EXPECT_EQ(r.fit.total, 12);
  EXPECT_EQ(r.heldout.total, 5);
  EXPECT_EQ(r.zsl.total, 6);
  ASSERT_EQ(r.losses.size(), 2u);
  EXPECT_EQ(r.spread.dims, testing::tiny_config().steps * testing::tiny_config().z_per_step);

  // The same seeds repeat the run: layouts, fit and scores.
  const ProbeRunResult again = run_slot_probe(*client, o);
  EXPECT_EQ(again.losses, r.losses);
  EXPECT_EQ(again.heldout.correct, r.heldout.correct);
  EXPECT_EQ(again.zsl.per_class, r.zsl.per_class);

  const nlohmann::json j = nlohmann::json::parse(probe_result_json(o, r));
  EXPECT_EQ(j.at("encoder_checkpoint"), ckpt);
  EXPECT_EQ(j.at("slots"), 5);
  EXPECT_DOUBLE_EQ(j.at("chance").get<double>(), 0.2);
  EXPECT_EQ(j.at("episodes").at("heldout"), 5);
  EXPECT_EQ(j.at("losses").size(), 2u);
  EXPECT_EQ(j.at("latent_spread").at("dims"), r.spread.dims);
  EXPECT_EQ(j.at("latent_spread").at("active"), r.spread.active);
  const std::pair<const char*, const ProbeScore*> sets[] = {{"fit", &r.fit}, {"heldout", &r.heldout}, {"zsl", &r.zsl}};
  for (const auto& [name, score] : sets) {
    const nlohmann::json& s = j.at(name);
    EXPECT_EQ(s.at("correct"), score->correct) << name;
    EXPECT_EQ(s.at("total"), score->total) << name;
    const double acc = s.at("accuracy").get<double>(), low = s.at("ci95")[0], high = s.at("ci95")[1];
    EXPECT_DOUBLE_EQ(acc, score->accuracy()) << name;
    EXPECT_LE(low, acc) << name;
    EXPECT_GE(high, acc) << name;
    EXPECT_LT(high - low, 1.0) << name;  // a real interval, not [0, 1]
    int64_t per_target_total = 0, per_target_correct = 0;
    for (const auto& [target, c] : s.at("per_target").items()) {
      per_target_total += c.at("total").get<int64_t>();
      per_target_correct += c.at("correct").get<int64_t>();
      EXPECT_EQ(c.at("correct"), score->per_class.at(target).first) << name << " " << target;
    }
    EXPECT_EQ(per_target_total, score->total) << name;
    EXPECT_EQ(per_target_correct, score->correct) << name;
  }
}

TEST(ProbeRun, RefusesBadSettingsNamingTheValuesBeforeItResetsAnEnv) {
  std::unique_ptr<Client> client = testing::connect_embedded_for_test();
  ProbeRunOptions o;
  o.encoder_checkpoint = "/nonexistent/draw.pt";
  o.heldout_episodes = 0;
  const std::string counts = error_of(*client, o);
  EXPECT_NE(counts.find("held-out 0"), std::string::npos) << counts;
  o.heldout_episodes = 10;
  o.encoder = "conv";
  const std::string conv = error_of(*client, o);
  EXPECT_NE(conv.find("takes no --encoder-ckpt (got /nonexistent/draw.pt)"), std::string::npos) << conv;
  o.encoder = "pixels";
  const std::string kind = error_of(*client, o);
  EXPECT_NE(kind.find("'pixels'"), std::string::npos) << kind;
}

}  // namespace
}  // namespace langground::trainer
