#include "trainer/policy/train_log.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "server/sim/atomic_file.h"

namespace langground::trainer {

namespace {

// The env steps (the second field) of a log row, or -1 for a row that does not hold them.
long long row_env_steps(const std::string& row) {
  const size_t comma = row.find(',');
  if (comma == std::string::npos) return -1;
  const char* first = row.c_str() + comma + 1;
  char* end = nullptr;
  const long long steps = std::strtoll(first, &end, 10);
  return end == first || *end != ',' ? -1 : steps;
}

}  // namespace

TrainLogWriter::TrainLogWriter(const std::string& path, int64_t checkpoint_steps) {
  const bool fresh = checkpoint_steps == 0;
  if (!fresh) prepare_train_log_for_resume(path, checkpoint_steps);
  file_ = std::fopen(path.c_str(), fresh ? "w" : "a");
  if (!file_) throw std::runtime_error("cannot open the training log '" + path + "': " + std::strerror(errno));
  // A resumed run whose log is missing or empty (a checkpoint copied into a new directory)
  // starts it with the header too, or the reader would take its first row for one.
  if (std::fseek(file_, 0, SEEK_END) == 0 && std::ftell(file_) == 0) {
    std::fprintf(file_, "%s\n", kTrainLogHeader);
    std::fflush(file_);
  }
}

TrainLogWriter::~TrainLogWriter() { std::fclose(file_); }

void TrainLogWriter::append(const TrainLogRow& r) {
  std::fprintf(file_, "%.2f,%lld,%lld,%lld,%.4f,%.4f,%.1f,%.4f\n", r.wall_s, static_cast<long long>(r.env_steps),
               static_cast<long long>(r.updates), static_cast<long long>(r.episodes), r.mean_reward, r.train_accuracy,
               r.steps_per_s, r.policy_entropy);
  std::fflush(file_);
}

void prepare_train_log_for_resume(const std::string& path, int64_t checkpoint_steps) {
  std::ifstream in(path);
  std::string header;
  if (!in || !std::getline(in, header)) return;
  bool changed = false;
  if (header != kTrainLogHeader && std::string(kTrainLogHeader).rfind(header, 0) == 0) {
    header = kTrainLogHeader;
    changed = true;
  }
  std::string kept = header + "\n", row;
  while (std::getline(in, row)) {
    // A row is kept if it is whole (a process killed mid-write leaves a last line without its
    // newline) and its env steps lie within the checkpoint.
    const bool whole = !in.eof();
    const long long steps = row_env_steps(row);
    if (!whole || steps < 0 || steps > checkpoint_steps) {
      changed = true;
      continue;
    }
    kept += row + "\n";
  }
  in.close();
  if (changed) sim::write_file_atomically(path, kept);
}

std::vector<TrainLogRow> read_train_log(const std::string& path) {
  std::vector<TrainLogRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> v;
    for (std::string f; std::getline(fields, f, ',');) v.push_back(std::atof(f.c_str()));
    if (v.size() < 6) continue;
    v.resize(8, 0.0);
    rows.push_back({v[0], static_cast<int64_t>(v[1]), static_cast<int64_t>(v[2]), static_cast<int64_t>(v[3]), v[4],
                    v[5], v[6], v[7]});
  }
  return rows;
}

}  // namespace langground::trainer
