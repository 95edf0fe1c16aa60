// langground-train encode: a dataset -> the frozen model's latent means, one row per frame.
#include <cstdio>

#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/encoder.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {

int cmd_encode(int argc, char** argv) {
  ArgParser args("encode",
                 "Encodes every frame of DIR with a trained checkpoint: the concatenated latent\n"
                 "means (beta-DRAW: 10 steps x 50 = 500 floats per frame), written as a float32\n"
                 ".npy array [frames, latent].");
  args.required("ckpt", "CKPT", "trained checkpoint")
      .required("data", "DIR", "dataset directory")
      .required("out", "FILE", "output .npy file")
      .flag("batch", "N", "frames per encode call", "64")
      .flag("threads", "N", "compute threads (0 = all cores)", "0")
      .toggle("quiet", "no progress line");
  if (!args.parse(argc, argv)) return 0;
  EncodeOptions o;
  o.checkpoint = args.str("ckpt");
  o.data_dir = args.str("data");
  o.out_path = args.str("out");
  o.batch = args.integer("batch");
  o.progress = !args.on("quiet");
  if (o.batch <= 0) throw UsageError("--batch must be > 0, got " + args.str("batch"));
  init_torch_runtime(args.int32("threads"));
  const int64_t n = encode_dataset(o);
  std::fprintf(stderr, "encode: wrote %lld rows to %s\n", (long long)n, o.out_path.c_str());
  return 0;
}

}  // namespace langground::trainer
