#include "trainer/policy/policy_checkpoint.h"

#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <torch/torch.h>

#include "server/sim/atomic_file.h"
#include "trainer/policy/run_record.h"

namespace langground::trainer {

using nlohmann::json;

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("cannot open it");
  std::string bytes(static_cast<size_t>(in.tellg()), '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) throw std::runtime_error("read failed");
  return bytes;
}

constexpr const char* kFormat = "langground-policy-1";

// The archive holds tensors and sub-archives only: the metadata travels as its JSON's bytes.
at::Tensor json_to_tensor(const json& j) {
  const std::string s = j.dump();
  auto t = torch::empty({static_cast<int64_t>(s.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<uint8_t>(), s.data(), s.size());
  return t;
}

json tensor_to_json(const at::Tensor& t) {
  auto c = t.contiguous();
  return json::parse(std::string(reinterpret_cast<const char*>(c.data_ptr<uint8_t>()), c.numel()));
}

json counters_json(const TrainCounters& c) {
  return {{"env_steps", c.env_steps}, {"updates", c.updates}, {"episodes", c.episodes},
          {"successes", c.successes}, {"wall_seconds", c.wall_seconds}};
}

TrainCounters counters_from(const json& j) {
  TrainCounters c;
  c.env_steps = j.at("env_steps").get<int64_t>();
  c.updates = j.at("updates").get<int64_t>();
  c.episodes = j.at("episodes").get<int64_t>();
  c.successes = j.at("successes").get<int64_t>();
  c.wall_seconds = j.at("wall_seconds").get<double>();
  return c;
}

}  // namespace

void save_training_checkpoint(const std::string& path, const PolicyBundle& b, const torch::optim::Optimizer* opt,
                              const std::string& opt_kind, const std::vector<int64_t>& worker_updates) {
  torch::serialize::OutputArchive ar, policy_ar;
  b.net->save(policy_ar);
  ar.write("policy", policy_ar);
  if (opt) {
    torch::serialize::OutputArchive opt_ar;
    opt->save(opt_ar);
    ar.write("optimizer", opt_ar);
  }
  json meta = {{"format", kFormat},
               {"policy_config", json::parse(b.net->config().to_json())},
               {"vocab", b.vocab.words()},
               {"encoder_checkpoint", b.encoder_checkpoint},
               {"counters", counters_json(b.counters)},
               {"optimizer", opt ? opt_kind : ""},
               {"worker_updates", worker_updates}};
  ar.write("meta", json_to_tensor(meta));
  // Through a flushed temp file renamed into place: a crash or a full disk leaves the previous
  // checkpoint whole.
  std::ostringstream bytes;
  ar.save_to(bytes);
  sim::write_file_atomically(path, bytes.str());
}

TrainingCheckpoint::TrainingCheckpoint() = default;
TrainingCheckpoint::~TrainingCheckpoint() = default;
TrainingCheckpoint::TrainingCheckpoint(TrainingCheckpoint&&) noexcept = default;

bool TrainingCheckpoint::restore_optimizer(torch::optim::Optimizer& optimizer, const std::string& kind) const {
  if (optimizer_kind != kind || !archive_) return false;
  torch::serialize::InputArchive opt_ar;
  archive_->read("optimizer", opt_ar);
  optimizer.load(opt_ar);
  return true;
}

TrainingCheckpoint load_training_checkpoint(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error("policy checkpoint '" + path + "' does not exist");
  TrainingCheckpoint out;
  out.archive_ = std::make_unique<torch::serialize::InputArchive>();
  try {
    const std::string bytes = file_bytes(path);
    out.fingerprint = bytes_fingerprint(bytes);
    out.archive_->load_from(bytes.data(), bytes.size());
    at::Tensor meta_t;
    out.archive_->read("meta", meta_t);
    json meta = tensor_to_json(meta_t);
    if (meta.at("format") != kFormat) throw std::runtime_error("unknown format");
    PolicyConfig cfg = PolicyConfig::from_json(meta.at("policy_config").dump());
    out.bundle.vocab = Vocabulary::from_words(meta.at("vocab").get<std::vector<std::string>>());
    out.bundle.encoder_checkpoint = meta.at("encoder_checkpoint").get<std::string>();
    out.bundle.counters = counters_from(meta.at("counters"));
    out.optimizer_kind = meta.at("optimizer").get<std::string>();
    out.worker_updates = meta.at("worker_updates").get<std::vector<int64_t>>();
    if (out.bundle.vocab.size() != cfg.vocab_size)
      throw std::runtime_error("its vocabulary has " + std::to_string(out.bundle.vocab.size()) +
                               " entries where its policy config says " + std::to_string(cfg.vocab_size));
    out.bundle.net = make_policy(cfg);
    // Loading swaps in the stored tensors whatever their shapes: hold them to the config's.
    std::map<std::string, std::vector<int64_t>> expected;
    for (const auto& p : out.bundle.net->named_parameters()) expected[p.key()] = p.value().sizes().vec();
    torch::serialize::InputArchive policy_ar;
    out.archive_->read("policy", policy_ar);
    out.bundle.net->load(policy_ar);
    for (const auto& p : out.bundle.net->named_parameters())
      if (p.value().sizes().vec() != expected[p.key()])
        throw std::runtime_error("parameter " + p.key() + " is " + c10::str(p.value().sizes()) +
                                 " where its config makes " + c10::str(at::IntArrayRef(expected[p.key()])));
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot load policy checkpoint '" + path + "': " + e.what());
  }
  return out;
}

PolicyBundle load_policy_checkpoint(const std::string& path) { return load_training_checkpoint(path).bundle; }

int64_t warm_start_policy(PolicyBundle& bundle, const std::string& path) {
  const PolicyBundle from = load_policy_checkpoint(path);
  const std::string ours = bundle.net->config().to_json(), theirs = from.net->config().to_json();
  PolicyConfig theirs_with_our_head = from.net->config();
  theirs_with_our_head.target_slots = bundle.net->config().target_slots;
  const bool adds_head = from.net->config().target_slots == 0 && theirs_with_our_head.to_json() == ours;
  if (ours != theirs && !adds_head)
    throw std::invalid_argument("warm start from '" + path + "': it holds the policy " + theirs + ", this run builds " + ours);
  if (from.vocab.words() != bundle.vocab.words())
    throw std::invalid_argument("warm start from '" + path + "': its vocabulary (" + std::to_string(from.vocab.size()) +
                                " tokens) is not this run's (" + std::to_string(bundle.vocab.size()) + " tokens)");
  if (adds_head) copy_shared_parameters(*bundle.net, *from.net);
  else copy_parameters(*bundle.net, *from.net);
  return from.counters.env_steps;
}

}  // namespace langground::trainer
