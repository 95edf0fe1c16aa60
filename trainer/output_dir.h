// Output directories of the trainer's commands (run directories, reports, videos). Torch-free.
#pragma once

#include <string>

namespace langground::trainer {

// Creates `path` and any missing parents; an existing directory is fine. Throws
// std::runtime_error naming `what`, the path and the reason when it cannot (a file in the way,
// no permission), so a run fails before it trains rather than when it first saves.
void ensure_output_dir(const std::string& path, const std::string& what);

}  // namespace langground::trainer
