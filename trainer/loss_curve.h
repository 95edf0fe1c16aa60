// The training loss curve: one row per epoch, kept as CSV and drawn as a PNG (OpenCV).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "server/sim/atomic_file.h"

namespace langground::trainer {

struct LossRow {
  int64_t epoch = 0;  // 1-based, the epoch just finished
  int64_t step = 0;   // optimizer steps so far
  double loss = 0, recon = 0, kl = 0;  // per-frame means over the epoch
  double frames_per_s = 0;
};

// Missing file -> empty; malformed file -> std::runtime_error naming the line.
std::vector<LossRow> read_loss_csv(const std::string& path);
// Writes path atomically (temporary file + rename).
void write_loss_csv(const std::string& path, const std::vector<LossRow>& rows);
// Loss, reconstruction and the KL term (loss - reconstruction: beta * KL, or beta * |KL - C| with a
// capacity, as weighted during each epoch) against epoch, log-scaled y axis.
void plot_loss_png(const std::string& path, const std::vector<LossRow>& rows, const std::string& title);

// Crash-safe writes (temp file + fsync + rename), shared with the server.
using sim::write_file_atomically;

}  // namespace langground::trainer
