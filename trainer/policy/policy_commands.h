// The phase-2 subcommands of langground-train (one file each: cmd_<name>.cpp).
#pragma once

namespace langground::trainer {

int cmd_train_policy(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_report(int argc, char** argv);
int cmd_run(int argc, char** argv);

}  // namespace langground::trainer
