// langground-train bench-conv: the A3C-GA conv stack's cost per layer and precision on this CPU.
#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/policy/bench_conv.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {

int cmd_bench_conv(int argc, char** argv) {
  ArgParser args("bench-conv",
                 "Measures the A3C-GA baseline's compute on this CPU: the core's GEMM ceiling\n"
                 "(fp32, bf16), each conv layer's forward and backward time in both precisions\n"
                 "(as --conv-precision runs them), and the policy's rollout rate (20 steps of\n"
                 "one batch, then backward: an A3C update without the envs). The default of one\n"
                 "thread and batch 8 is one A3C worker's share.");
  args.flag("batch", "B", "frames per step (envs per worker)", "8")
      .flag("iters", "N", "timed repetitions per measurement (median reported)", "5")
      .flag("threads", "N", "compute threads (0 = all cores)", "1");
  if (!args.parse(argc, argv)) return 0;
  BenchConvOptions o;
  o.batch = args.integer("batch");
  o.iters = args.integer("iters");
  if (o.batch <= 0 || o.batch > 256) throw UsageError("--batch must be in 1..256, got " + args.str("batch"));
  if (o.iters <= 0) throw UsageError("--iters must be > 0, got " + args.str("iters"));
  init_torch_runtime(args.int32("threads"));
  bench_conv(o);
  return 0;
}

}  // namespace langground::trainer
