// What a run directory's run.json says its policy learns from, and the check that a resumed run
// goes on learning the same thing. Torch-free.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace langground::trainer {

struct RunRecord {
  std::string label;
  std::string encoder, encoder_checkpoint;
  std::string encoder_fingerprint;  // file_fingerprint of encoder_checkpoint; empty: conv, or an older run.json
  std::string difficulty, scenario, scenario_file;
  uint64_t seed = 0;
  double living_reward = 0;
};

// FNV-1a (64-bit) of a file's bytes as 16 hex digits: tells two checkpoints apart whatever their
// paths. Throws std::runtime_error naming the path when it cannot be read.
std::string file_fingerprint(const std::string& path);
// The same fingerprint of bytes already in memory (equal to file_fingerprint of a file holding them).
std::string bytes_fingerprint(const std::string& bytes);

// The record in a run.json; nullopt when the file does not exist (a fresh directory, or a run
// killed before it finished its first call). Throws std::runtime_error naming the file when it is
// not a run record. Fields an older run.json lacks read as empty (living reward: 0, its default then).
std::optional<RunRecord> read_run_record(const std::string& run_json);

// A resume goes on with another --lr, --steps, schedule, workers or envs, but not another task or
// latent: a different encoder, encoder checkpoint (by fingerprint, when both are known),
// difficulty, scenario, scenario file or seed throws std::invalid_argument naming each change and
// the way to get it (a new --out with --init-policy). Returns notes for changes that are allowed
// but change the task's reward (the living reward).
std::vector<std::string> check_resume(const RunRecord& recorded, const RunRecord& now, const std::string& run_dir);

}  // namespace langground::trainer
