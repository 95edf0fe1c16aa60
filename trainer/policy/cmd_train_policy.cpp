#include <filesystem>

#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/interrupt.h"
#include "trainer/policy/policy_runs.h"

namespace langground::trainer {

int cmd_train_policy(int argc, char** argv) {
  ArgParser args("train-policy",
                 "A3C + GAE on the grounding task through the client SDK: a gated-attention policy over a "
                 "frozen beta-DRAW/VAE latent (--encoder draw|vae) or the A3C-GA conv baseline (--encoder conv). "
                 "Rerunning the same command resumes from OUT/policy.pt; Ctrl-C stops after the current updates "
                 "and checkpoints (a second Ctrl-C ends at once).");
  args.required("out", "DIR", "run directory: policy.pt, train_log.csv, config.json, run.json")
      .flag("encoder", "draw|vae|conv", "frame representation", "draw")
      .flag("encoder-ckpt", "CKPT", "train-draw checkpoint for draw / vae", "")
      .flag("conv-precision", "fp32|bf16", "conv layers' arithmetic (bf16: ~1.6x faster with AVX512-BF16)", "fp32")
      .flag("difficulty", "easy|medium|hard", "layout", "easy")
      .flag("steps", "N", "env steps in total (all workers)", "200000")
      .flag("workers", "N", "A3C workers (threads), each with its own envs and model copy", "2")
      .flag("envs-per-worker", "N", "envs each worker steps as one batch (auto: 16; 8 for --encoder conv)", "auto")
      .flag("rollout", "N", "n-step rollout length", "20")
      .flag("threads-per-worker", "N", "LibTorch threads per worker (0: cores / workers)", "0")
      .flag("tau", "T", "GAE lambda (the baseline: 1.0)", "1.0")
      .flag("rollout-epochs", "K", "passes over each rollout: 1 = A3C; K > 1 replays it with PPO's clipped ratio", "1")
      .flag("ratio-clip", "E", "PPO clip of the replays' probability ratio to [1 - E, 1 + E]", "0.2")
      .flag("update-order", "rounds|arrival",
            "rounds: workers update in a fixed order, so a seed repeats exactly; arrival: asynchronous A3C",
            "rounds")
      .flag("optimizer", "adam|sgd", "shared Adam or the seed's SGD", "adam")
      .flag("lr", "LR", "learning rate (auto: 1e-3; 1e-4 for --encoder conv with Adam)", "auto")
      .flag("lr-schedule", "constant|linear", "linear: annealed to 0 at --steps (A3C's schedule)", "constant")
      .flag("entropy", "C", "entropy bonus", "0.01")
      .flag("living-reward", "R", "training reward per step that reaches nothing (the benchmark's suggested value)", "-0.005")
      .flag("seed", "S", "seed of envs, sampling and initialisation", "1")
      .flag("label", "TEXT", "name in the results table (default: from the encoder)", "")
      .flag("scenario", "NAME", "server scenario", "benchmark")
      .flag("scenario-file", "FILE",
            "scenario JSON whose train instructions give the vocabulary (default: the benchmark's, or "
            "DIR/NAME.json for --scenario NAME from --scenario-dir DIR)",
            "")
      .flag("target-coef", "C",
            "weight of a supervised head that names, at every step, where the instruction's object stands "
            "among the layout's objects (ground truth, training only; its gradient shares the norm clip, "
            "so large values shrink the policy's step); 0: plain A3C; at most 100",
            "0")
      .flag("init-policy", "CKPT", "start from this policy.pt's weights (fresh optimizer and step counters)", "")
      .flag("log-every", "SECONDS", "progress line and CSV row interval", "5");
  add_connection_flags(args);
  if (!args.parse(argc, argv)) return 0;
  TrainPolicyOptions o;
  o.out_dir = args.str("out");
  o.encoder = args.str("encoder");
  o.encoder_checkpoint = args.str("encoder-ckpt");
  o.conv_precision = args.str("conv-precision");
  o.difficulty = args.str("difficulty");
  o.total_steps = args.integer("steps");
  o.workers = args.int32("workers");
  if (args.str("envs-per-worker") != "auto") o.envs_per_worker = args.int32("envs-per-worker");
  o.rollout = args.int32("rollout");
  o.threads_per_worker = args.int32("threads-per-worker");
  o.tau = args.number("tau");
  o.rollout_epochs = args.int32("rollout-epochs");
  o.ratio_clip = args.number("ratio-clip");
  o.target_coef = args.number("target-coef");
  o.update_order = args.str("update-order");
  o.optimizer = args.str("optimizer");
  if (args.str("lr") != "auto") o.lr = args.number("lr");
  o.lr_schedule = args.str("lr-schedule");
  o.entropy = args.number("entropy");
  o.living_reward = args.number("living-reward");
  o.seed = args.unsigned_integer("seed");
  o.label = args.str("label");
  o.scenario = args.str("scenario");
  o.scenario_file = args.str("scenario-file");
  // A scenario from the embedded server's directory gives the vocabulary unless a file is named.
  if (o.scenario_file.empty() && o.scenario != "benchmark" && !args.str("scenario-dir").empty())
    o.scenario_file =
        (std::filesystem::path(args.str("scenario-dir")) / (o.scenario + ".json")).lexically_normal().string();
  o.init_policy = args.str("init-policy");
  o.log_every_s = args.number("log-every");
  auto client = connect(connection_options(args));
  o.interrupt = &install_interrupt_flag();
  return train_policy(*client, o) ? 0 : 130;  // 128 + SIGINT, as a shell reports an interrupted command
}

}  // namespace langground::trainer
