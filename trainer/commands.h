// The langground-train subcommands, one file each (cmd_<name>.cpp). argv holds the flags after
// the subcommand name. To add one: write cmd_<name>.cpp and add a line to the table in main.cpp.
#pragma once

namespace langground::trainer {

int cmd_collect(int argc, char** argv);
int cmd_train_draw(int argc, char** argv);
int cmd_encode(int argc, char** argv);
int cmd_figures(int argc, char** argv);
int cmd_bench_draw(int argc, char** argv);
int cmd_bench_conv(int argc, char** argv);
int cmd_probe(int argc, char** argv);
int cmd_train_policy(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_report(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_weight_instructions(int argc, char** argv);

}  // namespace langground::trainer
