// langground-train probe: how much of the grounding a frozen representation holds, by supervision.
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "server/sim/atomic_file.h"
#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/connection.h"
#include "trainer/output_dir.h"
#include "trainer/policy/probe_run.h"

namespace langground::trainer {
namespace {

std::string rate(const ProbeScore& s, const std::string& cls) {
  const auto it = s.per_class.find(cls);
  if (it == s.per_class.end() || it->second.second == 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f (%lld)", static_cast<double>(it->second.first) / it->second.second,
                static_cast<long long>(it->second.second));
  return b;
}

// Overall accuracy per set, then one row per target class (accuracy and episodes per set).
void print_scores(const ProbeRunResult& r) {
  std::printf("%-18s %14s %14s %14s\n", "target", "fit", "held-out", "zsl");
  std::printf("%-18s %14.3f %14.3f %14.3f\n", "all", r.fit.accuracy(), r.heldout.accuracy(), r.zsl.accuracy());
  std::set<std::string> classes;
  for (const ProbeScore* s : {&r.fit, &r.heldout, &r.zsl})
    for (const auto& entry : s->per_class) classes.insert(entry.first);
  for (const std::string& c : classes)
    std::printf("%-18s %14s %14s %14s\n", c.c_str(), rate(r.fit, c).c_str(), rate(r.heldout, c).c_str(),
                rate(r.zsl, c).c_str());
}

// Latent probes only: how many dimensions vary across the fit frames; the rest are near-constant.
void print_spread(const LatentSpread& s) {
  if (s.dims == 0) return;
  std::printf("latent: %lld of %lld dims vary across the fit frames (std > %.2f", static_cast<long long>(s.active),
              static_cast<long long>(s.dims), s.min_std);
  if (s.active > 0)
    std::printf("; %.2f-%.2f among them); the rest are near-constant (inactive)\n", s.min_active_std, s.max_std);
  else
    std::printf("; the largest is %.2f): every dimension is near-constant (inactive)\n", s.max_std);
}

}  // namespace

int cmd_probe(int argc, char** argv) {
  ArgParser args("probe",
                 "Supervised probe of a frozen representation: the latent policy's network learns,\n"
                 "from the first frame of an episode, which object (left to right) the instruction\n"
                 "names. Fitted on train-instruction layouts; scored on held-out layouts and on the\n"
                 "zero-shot instructions. Next to a policy's greedy accuracy it tells whether the\n"
                 "representation or the reinforcement learning falls short. --encoder conv fits\n"
                 "the A3C-GA conv network end to end on the pixels instead: whether that network\n"
                 "can ground the instructions at all when it is told the answer.");
  args.flag("encoder", "latent|conv", "a frozen checkpoint's latent, or the A3C-GA conv network from pixels",
            "latent")
      .flag("encoder-ckpt", "CKPT", "beta-DRAW or VAE checkpoint (train-draw --out); latent only", "")
      .flag("width", "PX", "conv only: frame width (0: the conv policy's own)", "0")
      .flag("height", "PX", "conv only: frame height (0: the conv policy's own)", "0")
      .flag("difficulty", "easy|medium|hard", "layout (Easy shows every object in the first frame)", "easy")
      .flag("fit-episodes", "N", "first frames to fit on; the accuracy rises with more, so compare latents at one size", "4000")
      .flag("heldout-episodes", "N", "first frames of new layouts, train instructions", "1000")
      .flag("zsl-episodes", "N", "first frames with the zero-shot instructions", "1000")
      .flag("epochs", "N", "passes over the fit set", "40")
      .flag("batch", "N", "minibatch", "256")
      .flag("lr", "LR", "Adam learning rate", "0.001")
      .flag("envs", "N", "envs reset together", "16")
      .flag("seed", "S", "layouts and probe initialisation", "0")
      .flag("scenario", "NAME", "server scenario", "benchmark")
      .flag("out", "FILE", "also write the result as JSON (settings, per-set accuracy with 95% CI, per target)", "");
  add_connection_flags(args);
  if (!args.parse(argc, argv)) return 0;
  if (args.str("encoder") != "conv" && (args.has("width") || args.has("height")))
    throw UsageError("--width/--height are for --encoder conv; a latent probe sees its checkpoint's frame size");
  ProbeRunOptions o;
  o.encoder = args.str("encoder");
  o.encoder_checkpoint = args.str("encoder-ckpt");
  o.conv_width = args.int32("width");
  o.conv_height = args.int32("height");
  o.difficulty = args.str("difficulty");
  o.fit_episodes = args.int32("fit-episodes");
  o.heldout_episodes = args.int32("heldout-episodes");
  o.zsl_episodes = args.int32("zsl-episodes");
  o.envs = args.int32("envs");
  o.seed = args.unsigned_integer("seed");
  o.scenario = args.str("scenario");
  o.probe.epochs = args.integer("epochs");
  o.probe.batch = args.integer("batch");
  o.probe.lr = args.number("lr");
  o.probe.seed = o.seed;
  // --out is checked before the minutes of frames and fitting.
  const std::string out = args.str("out");
  if (!out.empty()) {
    if (std::filesystem::is_directory(out)) throw UsageError("--out " + out + ": is a directory; expected a file");
    ensure_output_file_dir(out, "probe result");
  }
  auto client = connect(connection_options(args));
  const ProbeRunResult r = run_slot_probe(*client, o);
  const std::string what = o.encoder == "conv" ? "the A3C-GA conv network on " + std::to_string(r.frame_width) +
                                                      "x" + std::to_string(r.frame_height) + " frames"
                                                : o.encoder_checkpoint;
  std::printf("probe: %s on %s, %lld slots (chance %.2f); loss %.3f after epoch 1, %.3f after %zu\n",
              what.c_str(), o.difficulty.c_str(), static_cast<long long>(r.slots), 1.0 / r.slots,
              r.losses.front(), r.losses.back(), r.losses.size());
  print_spread(r.spread);
  std::printf("accuracy naming the target's slot from the first frame (fit %lld, held-out %lld, zsl %lld episodes):\n",
              static_cast<long long>(r.fit.total), static_cast<long long>(r.heldout.total),
              static_cast<long long>(r.zsl.total));
  print_scores(r);
  if (!out.empty()) {
    sim::write_file_atomically(out, probe_result_json(o, r) + "\n");
    std::printf("written %s\n", out.c_str());
  }
  return 0;
}

}  // namespace langground::trainer
