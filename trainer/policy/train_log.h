// The A3C trainer's CSV log (DIR/train_log.csv): one row per progress report, written while the
// run goes on, trimmed on resume, read back by `report` for Figure 5. Torch-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace langground::trainer {

inline constexpr const char* kTrainLogHeader =
    "wall_s,env_steps,updates,episodes,mean_reward,train_accuracy,steps_per_s,policy_entropy";

struct TrainLogRow {
  double wall_s = 0;  // accumulated over resumed runs
  int64_t env_steps = 0, updates = 0, episodes = 0;
  double mean_reward = 0, train_accuracy = 0;  // over the last finished episodes
  double steps_per_s = 0;
  double policy_entropy = 0;  // nats per step, mean over the updates since the last row
};

// Appends rows to a run's log. A fresh run (checkpoint_steps == 0) starts the file with the
// header; a resumed one keeps the rows its checkpoint covers (prepare_train_log_for_resume) and
// appends after them. Throws std::runtime_error naming the path when it cannot be opened.
class TrainLogWriter {
 public:
  TrainLogWriter(const std::string& path, int64_t checkpoint_steps);
  ~TrainLogWriter();
  TrainLogWriter(const TrainLogWriter&) = delete;
  TrainLogWriter& operator=(const TrainLogWriter&) = delete;
  void append(const TrainLogRow& row);  // flushed at once: the log is watched while a run goes on

 private:
  std::FILE* file_ = nullptr;
};

// Readies a resumed run's log to be appended to. Rows past the checkpoint's env steps were logged
// after its last checkpoint and are trained again from it: they go, or the log would hold those
// steps twice (a run stopped by a kill, or by a second Ctrl-C). So does a last row a kill cut off
// mid-write. A log written before the entropy column existed gets the column's name in its
// header (its rows simply lack the last field). Does nothing when the file does not exist.
void prepare_train_log_for_resume(const std::string& path, int64_t checkpoint_steps);

// The rows of a log with at least the first six fields (older logs lack the last two, which read
// as 0). A missing file gives no rows.
std::vector<TrainLogRow> read_train_log(const std::string& path);

}  // namespace langground::trainer
