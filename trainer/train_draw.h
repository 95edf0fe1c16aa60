// Training beta-DRAW (or the VAE baseline) on a frame dataset: Adam, a checkpoint after every
// epoch, resume from the checkpoint when the same command is run again, a loss curve (CSV + PNG)
// beside the checkpoint. Deterministic for a seed: the shuffle and the reparametrisation noise of
// epoch e come from generators seeded with (seed, e), so a resumed run continues exactly as an
// uninterrupted one would.
#pragma once

#include <cstdint>
#include <string>

#include "trainer/model_config.h"

namespace langground::trainer {

struct TrainDrawOptions {
  std::string data_dir;
  std::string out_path;  // the checkpoint; <stem>.loss.csv and <stem>.loss.png go beside it
  ModelConfig model;     // channels/height/width are taken from the dataset
  double beta = 1;
  // The KL weight grows linearly from 0 to beta over this many epochs (0: beta from the start).
  // A large beta applied from the first step lets the posterior collapse onto the prior before
  // the decoder has learned to use the latent; the warm-up gives it that time.
  double beta_warmup_epochs = 0;
  // The KL target in nats per frame (loss_terms' capacity), raised linearly from 0 to kl_capacity
  // over capacity_epochs (0: the full target from the start); kl_capacity 0 is the plain beta-VAE
  // objective.
  double kl_capacity = 0;
  double capacity_epochs = 0;
  int64_t epochs = 1;
  int64_t batch = 64;
  double lr = 1e-3;
  uint64_t seed = 0;
  bool progress = true;  // a progress line on stderr
};

struct TrainDrawResult {
  int64_t epochs_done = 0;  // epochs completed in total (including resumed ones)
  int64_t epochs_run = 0;   // epochs run by this call
  int64_t steps = 0;
  double last_loss = 0;     // per-frame mean of the last epoch run (0 if none)
  double frames_per_s = 0;  // of this call
};

TrainDrawResult train_draw(const TrainDrawOptions& options);

// The value of a linear ramp to `target` over `ramp_steps` at optimizer step `step` (0-based): the
// KL weight under its warm-up, the KL capacity under its schedule. No ramp (<= 0): the target.
double ramped(double target, double ramp_steps, int64_t step);

// Where the loss curve of a checkpoint goes: "run/draw.pt" -> "run/draw.loss.csv" / ".png".
std::string loss_csv_path(const std::string& checkpoint);
std::string loss_png_path(const std::string& checkpoint);

}  // namespace langground::trainer
