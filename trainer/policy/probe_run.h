// `langground-train probe` as a library call: first frames of fresh episodes through the client
// SDK, encoded by a frozen beta-DRAW / VAE checkpoint (or kept as pixels for the A3C-GA conv
// network), then the slot probe (slot_probe.h) fitted on train-instruction layouts and scored on
// held-out layouts (MT-like) and on the zero-shot instructions (ZSL-like).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "langground/langground.h"
#include "trainer/policy/slot_probe.h"

namespace langground::trainer {

struct ProbeRunOptions {
  std::string encoder = "latent";  // "latent": the checkpoint's frozen encoder; "conv": A3C-GA from pixels
  std::string encoder_checkpoint;  // latent only
  // conv only: the frames it sees; 0 takes the conv policy's own (PolicyConfig). A latent probe
  // sees the checkpoint's frame size and rejects these.
  int conv_width = 0, conv_height = 0;
  std::string difficulty = "easy";
  std::string scenario = "benchmark";
  int fit_episodes = 4000, heldout_episodes = 1000, zsl_episodes = 1000, envs = 16;
  uint64_t seed = 0;
  ProbeOptions probe;
};

struct ProbeRunResult {
  int64_t slots = 0;
  int frame_width = 0, frame_height = 0;  // the frames the probe saw
  std::vector<double> losses;  // per epoch
  ProbeScore fit, heldout, zsl;
  LatentSpread spread;  // of the fit set's latents (dims = 0 for conv or under 2 fit frames)
};

ProbeRunResult run_slot_probe(Client& client, const ProbeRunOptions& options);

// The run as JSON (what `probe --out` writes): the settings, the frames, the loss per epoch, the
// latent's spread and, per set, correct / total, accuracy with its 95% Wilson interval and the
// per-target breakdown, so probes can be compared and tabulated without parsing the printout.
std::string probe_result_json(const ProbeRunOptions& options, const ProbeRunResult& result);

}  // namespace langground::trainer
