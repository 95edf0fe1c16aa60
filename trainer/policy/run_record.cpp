#include "trainer/policy/run_record.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "trainer/dataset.h"

namespace langground::trainer {

std::string file_fingerprint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "' to fingerprint it");
  uint64_t h = kFnv1a64Offset;  // the dataset checksum's FNV-1a, over the file in 64 KiB reads
  std::vector<char> buf(1 << 16);
  while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
    h = fnv1a64_update(h, buf.data(), static_cast<size_t>(in.gcount()));
    if (in.eof()) break;
  }
  return checksum_hex(h);
}

std::string bytes_fingerprint(const std::string& bytes) {
  return checksum_hex(fnv1a64_update(kFnv1a64Offset, bytes.data(), bytes.size()));
}

std::optional<RunRecord> read_run_record(const std::string& run_json) {
  std::ifstream in(run_json);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    RunRecord r;
    r.label = j.value("label", "");
    r.encoder = j.value("encoder", "");
    r.encoder_checkpoint = j.value("encoder_checkpoint", "");
    r.encoder_fingerprint = j.value("encoder_fingerprint", "");
    r.difficulty = j.value("difficulty", "");
    r.scenario = j.value("scenario", "");
    r.scenario_file = j.value("scenario_file", "");
    // nlohmann would read -1 as 2^64 - 1, a seed no run had.
    if (j.contains("seed") && !j.at("seed").is_number_unsigned())
      throw std::runtime_error("'" + run_json + "' is not a train-policy run record: its \"seed\" is " +
                               j.at("seed").dump() + ", not an unsigned integer (fix or remove it to resume this run)");
    r.seed = j.value("seed", uint64_t{0});
    r.living_reward = j.value("living_reward", 0.0);
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("'" + run_json + "' is not a train-policy run record: " + e.what() +
                             " (fix or remove it to resume this run)");
  }
}

std::vector<std::string> check_resume(const RunRecord& recorded, const RunRecord& now, const std::string& run_dir) {
  std::vector<std::string> changes;
  auto compare = [&](const char* flag, const std::string& before, const std::string& after) {
    if (before != after) changes.push_back(std::string(flag) + " '" + after + "' (the run has '" + before + "')");
  };
  compare("--encoder", recorded.encoder, now.encoder);
  if (!recorded.encoder_fingerprint.empty() && !now.encoder_fingerprint.empty() &&
      recorded.encoder_fingerprint != now.encoder_fingerprint)
    changes.push_back("--encoder-ckpt '" + now.encoder_checkpoint + "' holds another model than the run's '" +
                      recorded.encoder_checkpoint + "' (fingerprint " + now.encoder_fingerprint + ", not " +
                      recorded.encoder_fingerprint + ")");
  compare("--difficulty", recorded.difficulty, now.difficulty);
  compare("--scenario", recorded.scenario, now.scenario);
  compare("--scenario-file", recorded.scenario_file, now.scenario_file);
  if (recorded.seed != now.seed)
    changes.push_back("--seed " + std::to_string(now.seed) + " (the run has " + std::to_string(recorded.seed) + ")");
  if (!changes.empty()) {
    std::ostringstream m;
    m << "cannot resume " << run_dir << " with another task or latent:";
    for (const std::string& c : changes) m << "\n  " << c;
    m << "\nrerun with the run's settings, or train from its weights in a new directory: --out NEW --init-policy "
      << run_dir << "/policy.pt";
    throw std::invalid_argument(m.str());
  }
  std::vector<std::string> notes;
  if (recorded.living_reward != now.living_reward) {
    std::ostringstream m;
    m << run_dir << " was trained with living reward " << recorded.living_reward << " so far; it goes on with "
      << now.living_reward << " (--living-reward)";
    notes.push_back(m.str());
  }
  return notes;
}

}  // namespace langground::trainer
