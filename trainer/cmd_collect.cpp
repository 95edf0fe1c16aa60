// langground-train collect: frames from benchmark envs (via the client SDK) -> a dataset.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "trainer/cli_args.h"
#include "trainer/collector.h"
#include "trainer/commands.h"
#include "trainer/dataset.h"
#include "trainer/connection.h"
#include "trainer/sdk_frame_source.h"

namespace langground::trainer {

int cmd_collect(int argc, char** argv) {
  ArgParser args("collect",
                 "Runs episodes with an exploring policy (forward-biased random actions held for\n"
                 "runs of 1..max-run steps) and records every frame into DIR (manifest.json +\n"
                 "frames.u8). The dataset appears only when complete.");
  args.required("out", "DIR", "dataset directory to create")
      .flag("episodes", "N", "episodes to run", "1000")
      .flag("difficulty", "D", "easy | medium | hard", "medium")
      .flag("split", "S", "instruction split: train | test", "train")
      .flag("seed", "S", "seed of the envs and of the policy", "0")
      .flag("width", "W", "frame width", "64")
      .flag("height", "H", "frame height", "64")
      .flag("forward-prob", "P", "probability that a run is 'move forward'", "0.5")
      .flag("max-run", "K", "longest run of one repeated action", "4")
      .flag("max-steps", "N", "step cap per episode", "30")
      .toggle("force", "replace DIR if it exists");
  add_connection_flags(args);
  if (!args.parse(argc, argv)) return 0;
  const std::string difficulty = args.str("difficulty");
  if (difficulty != "easy" && difficulty != "medium" && difficulty != "hard")
    throw UsageError("--difficulty must be easy, medium or hard, got '" + difficulty + "'");
  const std::string split = args.str("split");
  if (split != "train" && split != "test")
    throw UsageError("--split must be train or test, got '" + split + "'");
  const int64_t width = args.integer("width"), height = args.integer("height");
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096)
    throw UsageError("--width/--height must be in 1..4096, got " + std::to_string(width) + "x" +
                     std::to_string(height));

  CollectOptions options;
  options.episodes = args.integer("episodes");
  options.max_steps = args.integer("max-steps");
  options.seed = args.unsigned_integer("seed");
  options.forward_prob = args.number("forward-prob");
  options.max_run = args.int32("max-run");
  if (options.episodes <= 0) throw UsageError("--episodes must be > 0, got " + args.str("episodes"));

  auto client = connect(connection_options(args));
  SdkSourceOptions sdk;
  sdk.difficulty = difficulty;
  sdk.split = split;
  sdk.seed = options.seed;
  sdk.width = int(width);
  sdk.height = int(height);
  std::unique_ptr<FrameSource> source = make_sdk_frame_source(*client, sdk);

  DatasetInfo info;
  info.difficulty = difficulty;
  info.seed = options.seed;
  info.width = int(width);
  info.height = int(height);
  DatasetWriter writer(args.str("out"), info, args.on("force"));
  const int64_t every = std::max<int64_t>(1, options.episodes / 100);
  const auto started = std::chrono::steady_clock::now();
  const CollectStats stats = collect_frames(*source, writer, options, [&](const CollectStats& s) {
    if (s.episodes % every != 0 && s.episodes != options.episodes) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double rate = s.frames / std::max(1e-9, elapsed);
    const double eta = elapsed / s.episodes * (options.episodes - s.episodes);
    std::fprintf(stderr, "\rcollect: %lld/%lld episodes, %lld frames, %.0f frames/s, ETA %.0f s   ",
                 (long long)s.episodes, (long long)options.episodes, (long long)s.frames, rate, eta);
  });
  writer.finish();
  std::fprintf(stderr, "\ncollect: wrote %lld frames from %lld episodes to %s (checksum %s)\n",
               (long long)stats.frames, (long long)stats.episodes, args.str("out").c_str(),
               checksum_hex(writer.info().checksum).c_str());
  return 0;
}

}  // namespace langground::trainer
