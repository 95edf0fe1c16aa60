// langground-train bench-draw: training and encoding frames/s of the paper's beta-DRAW.
#include "trainer/bench_draw.h"
#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {

int cmd_bench_draw(int argc, char** argv) {
  ArgParser args("bench-draw",
                 "Measures training (forward + backward + Adam) frames/s at batch 64 and encoding\n"
                 "frames/s at batch 1, 16 and 64 for the paper's configuration (T = 10, N = 15,\n"
                 "LSTMs 512, z = 50, 64x64 frames) or the given LSTM and frame sizes, on random\n"
                 "frames, and names the BLAS library in use.");
  args.flag("iters", "N", "timed iterations per measurement (median reported)", "10")
      .flag("model", "KIND", "draw | vae", "draw")
      .flag("threads", "N", "compute threads (0 = all cores)", "0")
      .flag("hidden", "N", "DRAW's encoder and decoder LSTM size (run --preset quick: 256; the VAE has none)", "512")
      .flag("width", "PX", "frame width", "64")
      .flag("height", "PX", "frame height", "64");
  if (!args.parse(argc, argv)) return 0;
  BenchDrawOptions o;
  o.train_iters = o.encode_iters = args.integer("iters");
  o.kind = args.str("model");
  o.hidden = args.integer("hidden");
  o.width = args.integer("width");
  o.height = args.integer("height");
  if (o.train_iters <= 0) throw UsageError("--iters must be > 0, got " + args.str("iters"));
  if (o.kind != "draw" && o.kind != "vae")
    throw UsageError("--model must be draw or vae, got '" + o.kind + "'");
  init_torch_runtime(args.int32("threads"));
  bench_draw(o);
  return 0;
}

}  // namespace langground::trainer
