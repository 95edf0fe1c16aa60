// Ctrl-C for long runs: the first SIGINT or SIGTERM only sets a flag that the run polls (it then
// finishes its current step and checkpoints); a second one ends the process the usual way. A
// second signal within kSameRequestSeconds of the first (not of the latest) is the same request, not a second
// one: `timeout` (without --foreground), a shell or a job runner may signal both the process and
// its group, and a run must not lose its last steps to one stop request delivered twice.
#pragma once

#include <atomic>

namespace langground::trainer {

inline constexpr double kSameRequestSeconds = 1.0;

const std::atomic<bool>& install_interrupt_flag();

}  // namespace langground::trainer
