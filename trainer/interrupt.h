// Ctrl-C for long runs: the first SIGINT or SIGTERM only sets a flag that the run polls (it then
// finishes its current step and checkpoints); a second one ends the process the usual way.
#pragma once

#include <atomic>

namespace langground::trainer {

const std::atomic<bool>& install_interrupt_flag();

}  // namespace langground::trainer
