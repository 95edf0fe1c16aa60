// langground-train: data collection, representation learning, policy training and evaluation.
#include <cstdio>
#include <cstring>
#include <string>

#include "trainer/cli_args.h"
#include "trainer/commands.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int, char**);
};

using namespace langground::trainer;
const Command kCommands[] = {
    {"collect", "record frames from environments into a dataset", cmd_collect},
    {"train-draw", "train beta-DRAW (or the VAE baseline) on a frame dataset", cmd_train_draw},
    {"encode", "encode a dataset with a trained model (latent means, .npy)", cmd_encode},
    {"figures", "reconstruction and latent-traversal figures (PNG)", cmd_figures},
    {"bench-draw", "training and encoding throughput of the paper's beta-DRAW", cmd_bench_draw},
    {"bench-conv", "the A3C-GA conv stack's cost per layer and precision", cmd_bench_conv},
    {"train-policy", "A3C + GAE grounding policy (draw / vae latent, or the A3C-GA conv baseline)", cmd_train_policy},
    {"eval", "greedy MT / ZSL accuracy with 95% intervals, per instruction, videos", cmd_eval},
    {"probe", "supervised probe: does a frozen latent hold where the named object is?", cmd_probe},
    {"report", "Table 1 (Markdown + CSV) and Figure 5 from run directories", cmd_report},
    {"run", "the main job: collect, train beta-DRAW, train A3C, evaluate, print the table", cmd_run},
    {"weight-instructions", "a curriculum scenario: train instructions repeated by a policy's MT errors",
     cmd_weight_instructions},
};

void usage(std::FILE* out) {
  std::fprintf(out, "usage: langground-train <command> [flags]   (<command> --help for its flags)\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(stdout);
    return 0;
  }
  for (const Command& c : kCommands)
    if (name == c.name) return guarded_main(c.name, c.run, argc - 2, argv + 2);
  std::fprintf(stderr, "langground-train: unknown command '%s'\n\n", name.c_str());
  usage(stderr);
  return 2;
}
