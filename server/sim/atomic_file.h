// Crash-safe file replacement, used for scenarios, checkpoints, datasets' manifests and reports.
#pragma once

#include <string>

namespace langground::sim {

// Writes `contents` to `path` atomically: a temp file in the same directory, fsync, rename, fsync
// of the directory. A crash at any moment leaves either the old file or the new one. Throws
// std::runtime_error naming the file and the system's reason.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace langground::sim
