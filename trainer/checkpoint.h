// Training checkpoints: one file holding the model configuration, the weights, the optimizer
// state and the progress counters, written atomically (temporary file, fsync, rename) so an
// interrupted run leaves either the previous checkpoint or the new one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "trainer/latent_model.h"

namespace torch::optim {
class Optimizer;
}

namespace langground::trainer {

struct TrainProgress {
  int64_t epoch = 0;  // epochs completed
  int64_t step = 0;   // optimizer steps completed
  double beta = 1;
  double beta_warmup_epochs = 0;  // beta ramps up linearly from 0 over these epochs
  double kl_capacity = 0;         // the KL target (nats), 0: none (TrainDrawOptions)
  double capacity_epochs = 0;     // ... raised linearly from 0 over these epochs
  uint64_t seed = 0;
  int64_t batch = 64;
  double lr = 1e-3;
  std::string data_checksum;  // the dataset trained on (hex FNV-1a 64)
};

void save_checkpoint(const std::string& path, const LatentModel& model,
                     const torch::optim::Optimizer* optimizer, const TrainProgress& progress);

struct Checkpoint {
  std::shared_ptr<LatentModel> model;
  TrainProgress progress;
  bool has_optimizer = false;
};
// Builds the model from the stored configuration and loads its weights. Throws
// std::runtime_error naming the path for a missing, truncated or foreign file.
Checkpoint load_checkpoint(const std::string& path);
// Restores the optimizer state saved with the checkpoint (the optimizer must have been made
// over the loaded model's parameters).
void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer);

}  // namespace langground::trainer
