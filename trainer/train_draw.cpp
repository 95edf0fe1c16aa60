#include "trainer/train_draw.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "trainer/checkpoint.h"
#include "trainer/dataset.h"
#include "trainer/loss_curve.h"
#include "trainer/output_dir.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {
namespace fs = std::filesystem;

std::string loss_csv_path(const std::string& checkpoint) {
  return (fs::path(checkpoint).parent_path() / fs::path(checkpoint).stem()).string() + ".loss.csv";
}
std::string loss_png_path(const std::string& checkpoint) {
  return (fs::path(checkpoint).parent_path() / fs::path(checkpoint).stem()).string() + ".loss.png";
}

namespace {

std::string hms(double seconds) {
  long s = long(std::max(0.0, seconds));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

// Distinct, reproducible streams per (seed, epoch, purpose).
uint64_t stream_seed(uint64_t seed, int64_t epoch, uint64_t purpose) {
  std::seed_seq seq{uint32_t(seed), uint32_t(seed >> 32), uint32_t(epoch), uint32_t(purpose)};
  uint32_t out[2];
  seq.generate(out, out + 2);
  return (uint64_t(out[0]) << 32) | out[1];
}

std::string format_beta(double beta) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", beta);
  return buf;
}

bool same_shape(const ModelConfig& a, const ModelConfig& b) { return a.to_json() == b.to_json(); }

// The settings a resumed run must share with its checkpoint (compared exactly).
bool same_settings(const TrainProgress& a, const TrainProgress& b) {
  return a.beta == b.beta && a.beta_warmup_epochs == b.beta_warmup_epochs && a.kl_capacity == b.kl_capacity &&
         a.capacity_epochs == b.capacity_epochs && a.seed == b.seed && a.batch == b.batch && a.lr == b.lr &&
         a.data_checksum == b.data_checksum;
}

// Those settings in words, for the refusal message.
std::string training_settings(const TrainProgress& p) {
  std::ostringstream s;
  s << std::setprecision(12) << "beta " << p.beta << " (warm-up " << p.beta_warmup_epochs << " epochs), KL capacity " << p.kl_capacity
    << " nats (over " << p.capacity_epochs << " epochs), seed " << p.seed << ", batch " << p.batch << ", lr "
    << p.lr << " on data " << p.data_checksum;
  return s.str();
}

}  // namespace

double ramped(double target, double ramp_steps, int64_t step) {
  if (!(ramp_steps > 0)) return target;
  return target * std::min(1.0, double(step + 1) / ramp_steps);
}

TrainDrawResult train_draw(const TrainDrawOptions& o) {
  if (o.epochs <= 0) throw std::invalid_argument("train-draw: --epochs must be > 0, got " + std::to_string(o.epochs));
  if (o.batch <= 0) throw std::invalid_argument("train-draw: --batch must be > 0, got " + std::to_string(o.batch));
  if (!(o.lr > 0)) throw std::invalid_argument("train-draw: --lr must be > 0, got " + std::to_string(o.lr));
  if (!(o.beta >= 0)) throw std::invalid_argument("train-draw: --beta must be >= 0, got " + std::to_string(o.beta));
  if (!(o.beta_warmup_epochs >= 0))
    throw std::invalid_argument("train-draw: --beta-warmup must be >= 0 epochs, got " +
                                std::to_string(o.beta_warmup_epochs));
  if (!(o.kl_capacity >= 0) || !(o.capacity_epochs >= 0))
    throw std::invalid_argument("train-draw: --kl-capacity and --capacity-epochs must be >= 0, got " +
                                std::to_string(o.kl_capacity) + " nats over " + std::to_string(o.capacity_epochs) +
                                " epochs");
  if (o.out_path.empty()) throw std::invalid_argument("train-draw: --out is empty");

  DatasetReader data(o.data_dir);
  const DatasetInfo& info = data.info();
  ModelConfig config = o.model;
  config.channels = info.channels;
  config.height = info.height;
  config.width = info.width;
  config.validate();
  const std::string checksum = checksum_hex(info.checksum);

  std::shared_ptr<LatentModel> model;
  TrainProgress asked;  // this run's settings, counters at 0
  asked.beta = o.beta;
  asked.beta_warmup_epochs = o.beta_warmup_epochs;
  asked.kl_capacity = o.kl_capacity;
  asked.capacity_epochs = o.capacity_epochs;
  asked.seed = o.seed;
  asked.batch = o.batch;
  asked.lr = o.lr;
  asked.data_checksum = checksum;
  TrainProgress progress = asked;
  bool resumed = false;
  if (fs::exists(o.out_path)) {
    Checkpoint ck = load_checkpoint(o.out_path);
    if (!same_shape(ck.model->config(), config))
      throw std::runtime_error("train-draw: " + o.out_path + " holds a different model (" +
                               ck.model->config().to_json() + ", asked for " + config.to_json() +
                               "); pass another --out to start a new run");
    if (!same_settings(asked, ck.progress))
      throw std::runtime_error("train-draw: " + o.out_path + " was trained with " + training_settings(ck.progress) +
                               "; this run asks for " + training_settings(asked) +
                               "; pass another --out to start a new run");
    model = ck.model;
    progress = ck.progress;
    resumed = true;
  } else {
    // Its folder (with any missing parents) now, not at the end of the first epoch: a checkpoint
    // that cannot be written would lose the epoch's minutes.
    ensure_output_file_dir(fs::absolute(o.out_path).string(), "checkpoint");
    torch::manual_seed(o.seed);
    model = make_model(config);
  }
  model->train();
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(o.lr));
  if (resumed) load_optimizer_state(o.out_path, optimizer);

  std::vector<LossRow> rows = read_loss_csv(loss_csv_path(o.out_path));
  rows.erase(std::remove_if(rows.begin(), rows.end(),
                            [&](const LossRow& r) { return r.epoch > progress.epoch; }),
             rows.end());

  TrainDrawResult result;
  result.epochs_done = progress.epoch;
  result.steps = progress.step;
  if (progress.epoch >= o.epochs) {
    if (o.progress)
      std::fprintf(stderr, "train-draw: %s already has %lld of %lld epochs; nothing to do\n",
                   o.out_path.c_str(), (long long)progress.epoch, (long long)o.epochs);
    return result;
  }
  if (o.progress && resumed)
    std::fprintf(stderr, "train-draw: resuming %s after epoch %lld (step %lld)\n",
                 o.out_path.c_str(), (long long)progress.epoch, (long long)progress.step);

  const int64_t n = data.size();
  const size_t frame_bytes = info.frame_bytes();
  const int64_t steps_per_epoch = (n + o.batch - 1) / o.batch;
  at::Tensor batch_u8 = at::empty({o.batch, config.channels, config.height, config.width}, at::kByte);
  at::Tensor batch_f = at::empty(batch_u8.sizes(), at::kFloat);
  std::vector<int64_t> order(n);

  using clock = std::chrono::steady_clock;
  const auto run_start = clock::now();
  auto last_print = run_start;
  int64_t frames_this_run = 0;
  const int64_t epochs_to_run = o.epochs - progress.epoch;

  for (int64_t epoch = progress.epoch + 1; epoch <= o.epochs; ++epoch) {
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 shuffle_rng(stream_seed(o.seed, epoch, 1));
    std::shuffle(order.begin(), order.end(), shuffle_rng);
    at::Generator noise = at::make_generator<at::CPUGeneratorImpl>(stream_seed(o.seed, epoch, 2));
    double sum_loss = 0, sum_recon = 0, sum_kl = 0;
    const auto epoch_start = clock::now();
    for (int64_t s = 0; s < steps_per_epoch; ++s) {
      const int64_t first = s * o.batch, count = std::min(o.batch, n - first);
      uint8_t* dst = batch_u8.data_ptr<uint8_t>();
      for (int64_t i = 0; i < count; ++i)
        std::memcpy(dst + size_t(i) * frame_bytes, data.frame(order[first + i]), frame_bytes);
      at::Tensor x = batch_f.narrow(0, 0, count);
      x.copy_(batch_u8.narrow(0, 0, count)).mul_(1.0f / 255.0f);

      const ModelOutput out = model->forward(x, noise);
      const double beta = ramped(o.beta, o.beta_warmup_epochs * steps_per_epoch, progress.step);
      const double capacity = ramped(o.kl_capacity, o.capacity_epochs * steps_per_epoch, progress.step);
      const LossTerms terms = loss_terms(out, beta, capacity);
      optimizer.zero_grad();
      terms.loss.backward();
      model->finish_backward();
      optimizer.step();
      ++progress.step;
      sum_loss += terms.loss.item<double>() * count;
      sum_recon += terms.recon.item<double>() * count;
      sum_kl += terms.kl.item<double>() * count;
      frames_this_run += count;

      const auto now = clock::now();
      if (o.progress && (now - last_print > std::chrono::seconds(2) || s + 1 == steps_per_epoch)) {
        last_print = now;
        const double elapsed = std::chrono::duration<double>(now - run_start).count();
        const double fps = frames_this_run / std::max(elapsed, 1e-9);
        const double frames_left =
            double(epochs_to_run) * double(n) - double(frames_this_run);
        std::fprintf(stderr,
                     "\repoch %lld/%lld step %lld/%lld loss %.2f (recon %.2f kl %.2f) "
                     "beta %g C %.1f %.0f frames/s ETA %s   ",
                     (long long)epoch, (long long)o.epochs, (long long)(s + 1),
                     (long long)steps_per_epoch, terms.loss.item<double>(),
                     terms.recon.item<double>(), terms.kl.item<double>(), beta, capacity, fps,
                     hms(frames_left / std::max(fps, 1e-9)).c_str());
      }
    }
    const double epoch_s = std::chrono::duration<double>(clock::now() - epoch_start).count();
    progress.epoch = epoch;
    save_checkpoint(o.out_path, *model, &optimizer, progress);
    rows.push_back({epoch, progress.step, sum_loss / n, sum_recon / n, sum_kl / n,
                    double(n) / std::max(epoch_s, 1e-9)});
    write_loss_csv(loss_csv_path(o.out_path), rows);
    plot_loss_png(loss_png_path(o.out_path), rows,
                  config.kind + " beta=" + format_beta(o.beta) +
                      (o.kl_capacity > 0 ? " C=" + format_beta(o.kl_capacity) + " nats" : "") + " (" +
                      std::to_string(n) + " frames)");
    if (o.progress) std::fputc('\n', stderr);
    result.epochs_run++;
    result.last_loss = sum_loss / n;
  }
  result.epochs_done = progress.epoch;
  result.steps = progress.step;
  result.frames_per_s =
      frames_this_run / std::max(1e-9, std::chrono::duration<double>(clock::now() - run_start).count());
  return result;
}

}  // namespace langground::trainer
