// langground-train run: the whole pipeline on one server (embedded by default): collect frames,
// train beta-DRAW, train the A3C policy on its latent, evaluate MT and ZSL, print Table 1.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "trainer/cli_args.h"
#include "trainer/collector.h"
#include "trainer/dataset.h"
#include "trainer/commands.h"
#include "trainer/output_dir.h"
#include "trainer/policy/policy_runs.h"
#include "trainer/policy/report.h"
#include "trainer/sdk_frame_source.h"
#include "trainer/figures.h"
#include "trainer/torch_runtime.h"
#include "trainer/train_draw.h"

namespace langground::trainer {

namespace {

struct Preset {
  const char* name;
  int64_t collect_episodes;
  int64_t draw_epochs;
  int64_t draw_hidden;  // beta-DRAW's encoder and decoder LSTM size
  int64_t draw_batch;   // frames per beta-DRAW step
  double beta;
  int64_t policy_steps;
  int envs_per_worker;  // A3C envs per worker (2 workers)
  int eval_episodes;
  const char* cost;  // on the 2-core reference machine
};

// quick uses beta = 1: in its ~2,200 optimizer steps a beta of 20 drives the KL to ~0.02 nats
// (posterior collapse), which leaves the policy nothing to see; the paper's beta = 20 needs the
// paper's training length. Its LSTMs of 256 instead of the paper's 512 train at 1.7x the frames/s
// and encode for A3C at 1.8x the env steps/s on an AVX2 CPU, with as good a latent at 10 epochs
// (probe 0.55 / 0.51 against 0.54 / 0.45; greedy MT 0.39 / ZSL 0.35 against 0.37 / 0.33 after
// 400 k A3C steps); 8 epochs and 320 k steps (16 minutes) fell to 0.25 / 0.27. 16 envs per
// worker: more updates per env step than 32, at ~1,060 steps/s against ~1,220 (measured).
// Batches of 32 frames instead of the paper's 64: twice the Adam steps in 10 epochs for 8-35% more
// time (210-257 against 278-283 frames/s, two seeds), and a latent that holds more of the
// grounding (probe 0.51-0.52 / 0.44-0.48 against 0.42-0.44 / 0.40-0.43); 16 was slower still and
// no better (0.50 / 0.41).
const Preset kPresets[] = {
    {"quick", 1000, 10, 256, 32, 1, 400000, 16, 500,
     "15-17 minutes on an AVX2-only CPU (10 beta-DRAW epochs at 240-290 frames/s, 400k A3C steps at "
     "990-1,160 steps/s), 11-13 with AVX-512 (313-392 frames/s, 1,265-1,700 steps/s)"},
    {"paper", 1000, 1000, 512, 64, 20, 10000000, 16, 1000,
     "about 16 h: 1000 beta-DRAW epochs on the ~14k frames of 1000 Medium episodes (~47 s each at "
     "the ~307 frames/s the training loop reaches) and 10M A3C steps (~2.6 h at ~1,060 steps/s)"},
};

const Preset& find_preset(const std::string& name) {
  for (const Preset& p : kPresets)
    if (name == p.name) return p;
  throw UsageError("--preset " + name + ": expected quick or paper");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int cmd_run(int argc, char** argv) {
  ArgParser args("run",
                 "The main job: collect Medium frames, train beta-DRAW, train A3C on its latent, evaluate "
                 "MT and ZSL and print the results table, all through the client SDK.");
  args.flag("preset", "quick|paper", "sizes of every stage", "quick")
      .flag("out", "DIR", "where everything goes", "runs/quick")
      .flag("difficulty", "easy|medium", "layout the policy learns", "easy")
      .flag("seed", "S", "seed of every stage", "1")
      .flag("policy-steps", "N", "override the preset's A3C env steps (> 0; default: the preset's)", "0")
      .flag("update-order", "rounds|arrival", "A3C's update order (train-policy --help)", "rounds")
      .flag("living-reward", "R", "A3C's training reward per step that reaches nothing", "-0.005")
      .flag("beta", "B", "override the preset's beta (> 0; default: the preset's)", "0");
  add_connection_flags(args);
  if (!args.parse(argc, argv)) return 0;
  const Preset& preset = find_preset(args.str("preset"));
  const std::string out = args.str("out");
  const uint64_t seed = args.unsigned_integer("seed");
  const std::string difficulty = args.str("difficulty");
  // An override is a positive number; 0 (the default) keeps the preset's.
  auto positive_override = [&](const char* flag) {
    if (args.has(flag) && !(args.number(flag) > 0))
      throw UsageError(std::string("--") + flag + " " + args.str(flag) + ": must be > 0 (leave it out for the preset's)");
  };
  positive_override("policy-steps");
  positive_override("beta");
  const int64_t policy_steps = args.has("policy-steps") ? args.integer("policy-steps") : preset.policy_steps;
  // The policy stage's settings are checked here, by A3C's own rules, not after the frames and
  // beta-DRAW.
  if (difficulty != "easy" && difficulty != "medium")
    throw UsageError("--difficulty " + difficulty + ": expected easy or medium");
  TrainPolicyOptions tp;
  tp.encoder = "draw";
  tp.encoder_checkpoint = out + "/draw.pt";
  tp.difficulty = difficulty;
  tp.out_dir = out + "/policy-draw-" + difficulty;
  tp.total_steps = policy_steps;
  tp.envs_per_worker = preset.envs_per_worker;
  tp.seed = seed;
  tp.update_order = args.str("update-order");
  tp.living_reward = args.number("living-reward");
  if (!std::isfinite(tp.living_reward))
    throw UsageError("--living-reward " + args.str("living-reward") + ": must be a finite number");
  try {
    a3c_config(tp).validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  ensure_output_dir(out, "run");
  init_torch_runtime(0);  // all cores and flushed denormals before beta-DRAW's first step
  const auto t0 = std::chrono::steady_clock::now();
  std::printf("run --preset %s (expected cost on 2 cores: %s) -> %s\n", preset.name, preset.cost, out.c_str());
  auto client = connect(connection_options(args));

  // 1. Frames for the representation: Medium episodes with the exploring policy.
  const std::string data = out + "/frames-medium";
  if (!std::ifstream(data + "/manifest.json").good()) {
    std::printf("[1/4] collecting %lld Medium episodes\n", static_cast<long long>(preset.collect_episodes));
    SdkSourceOptions so;
    so.difficulty = "medium";
    so.seed = seed;
    auto source = make_sdk_frame_source(*client, so);
    DatasetInfo info;
    info.difficulty = "medium";
    info.seed = seed;
    DatasetWriter writer(data, info);
    CollectOptions co;
    co.episodes = preset.collect_episodes;
    co.seed = seed;
    CollectStats st = collect_frames(*source, writer, co);
    writer.finish();
    std::printf("      %lld frames from %lld episodes (%.0f s)\n", static_cast<long long>(st.frames),
                static_cast<long long>(st.episodes), seconds_since(t0));
  }
  // 2. beta-DRAW.
  TrainDrawOptions td;
  td.data_dir = data;
  td.out_path = tp.encoder_checkpoint;
  td.beta = args.has("beta") ? args.number("beta") : preset.beta;
  td.epochs = preset.draw_epochs;
  td.model.enc_hidden = td.model.dec_hidden = preset.draw_hidden;
  td.batch = preset.draw_batch;
  std::printf("[2/4] training beta-DRAW (beta = %g, LSTMs of %lld, %lld epochs of batch %lld)\n", td.beta,
              static_cast<long long>(preset.draw_hidden), static_cast<long long>(td.epochs),
              static_cast<long long>(td.batch));
  td.seed = seed;
  TrainDrawResult dr = train_draw(td);
  std::printf("      loss %.1f per frame, %.0f frames/s (%.0f s)\n", dr.last_loss, dr.frames_per_s, seconds_since(t0));
  FiguresOptions fo;
  fo.checkpoint = td.out_path;
  fo.data_dir = data;
  fo.out_dir = out + "/figures";
  fo.max_grids = 10;
  make_figures(fo);
  std::printf("      figures (reconstructions, per-step canvases, latent traversals) in %s\n", fo.out_dir.c_str());
  // 3. The policy.
  std::printf("[3/4] training the A3C policy on the beta-DRAW latent (%s, %lld env steps)\n", difficulty.c_str(),
              static_cast<long long>(policy_steps));
  train_policy(*client, tp);
  // 4. Evaluation and the table.
  std::printf("[4/4] evaluating (%d episodes each)\n", preset.eval_episodes);
  for (const char* split : {"train", "test"}) {
    EvalOptions eo;
    eo.policy = tp.out_dir + "/policy.pt";
    eo.difficulty = difficulty;
    eo.split = split;
    eo.episodes = preset.eval_episodes;
    eo.out = tp.out_dir + "/eval-" + difficulty + "-" + (std::string(split) == "train" ? "mt" : "zsl") + ".json";
    eo.videos = 2;
    eo.video_dir = tp.out_dir + "/videos-" + split;
    EvalResult r = evaluate_policy(*client, eo);
    std::printf("%s", describe(r, std::string(split) == "train" ? "MT" : "ZSL", 3).c_str());
  }
  auto rows = collect_table({tp.out_dir});
  std::printf("\n%s\n", table_markdown(rows).c_str());
  plot_learning_curves({tp.out_dir}, out);
  std::printf("run done in %.0f s; everything is under %s\n", seconds_since(t0), out.c_str());
  return 0;
}

}  // namespace langground::trainer
