// Holds a run directory for one training process: a second train-policy on the same --out would
// append to the same log and overwrite the same checkpoint. The lock (flock on DIR/.lock) goes
// with the process, however it ends. Torch-free.
#pragma once

#include <string>

namespace langground::trainer {

class RunDirLock {
 public:
  // Throws std::runtime_error naming the directory (and the holder's pid) when another process
  // holds it, or when DIR/.lock cannot be opened. DIR must exist.
  explicit RunDirLock(const std::string& dir);
  ~RunDirLock();
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace langground::trainer
