// Output directories of the trainer's commands (run directories, reports, videos). Torch-free.
#pragma once

#include <string>

namespace langground::trainer {

// Creates `path` and any missing parents; an existing directory is fine. Throws
// std::runtime_error naming `what`, the path and the reason when it cannot (a file in the way,
// no permission), so a run fails before it trains rather than when it first saves.
void ensure_output_dir(const std::string& path, const std::string& what);

// The folder of the output file `file` (a result, a checkpoint, a scenario), made as above before
// the work that fills it, so a bad path costs nothing. A bare file name needs no folder.
void ensure_output_file_dir(const std::string& file, const std::string& what);

}  // namespace langground::trainer
