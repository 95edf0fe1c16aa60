#include "trainer/policy/probe_run.h"

#include <memory>
#include <stdexcept>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "trainer/connection.h"
#include "trainer/encoder.h"
#include "trainer/policy/evaluate.h"
#include "trainer/policy/observation.h"
#include "trainer/policy/policy_net.h"
#include "trainer/policy/scripted_agent.h"
#include "trainer/policy/sdk_env_batch.h"
#include "trainer/policy/vocabulary.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {
namespace {

// Resets `envs` envs round after round (fresh seeds each time) until `episodes` first frames are
// in; with an encoder each frame is encoded at once, so only the latents are kept, without one
// the frames are kept as they arrive (uint8).
ProbeSet first_frames(Client& client, const Encoder* encoder, InstructionTable& table, const EnvOptions& base,
                      int episodes, int envs, int64_t* slots) {
  SdkEnvBatch batch(client, envs, base);
  std::vector<at::Tensor> features;
  std::vector<int64_t> instruction, label;
  ProbeSet set;
  for (uint64_t round = 0; static_cast<int>(label.size()) < episodes; ++round) {
    const std::vector<StepResult>& obs = batch.reset(base.seed + round * static_cast<uint64_t>(envs));
    features.push_back(encoder ? policy_features(obs, encoder) : frames_to_tensor(obs));
    for (const StepResult& r : obs) {
      const GroundTruth& t = r.info.truth;
      if (*slots == 0) *slots = static_cast<int64_t>(t.objects.size());
      if (static_cast<int64_t>(t.objects.size()) != *slots)
        throw std::runtime_error("probe: layouts of " + base.difficulty + " hold " + std::to_string(*slots) +
                                 " and " + std::to_string(t.objects.size()) +
                                 " objects; the probe needs one count");
      instruction.push_back(table.id(r.observation.instruction));
      label.push_back(correct_slot_left_to_right(t));
      set.target_class.push_back(t.objects.at(t.correct_slot).class_name);
    }
  }
  set.features = torch::cat(features).slice(0, 0, episodes).contiguous();
  set.instruction = torch::tensor(instruction, torch::kInt64).slice(0, 0, episodes).clone();
  set.label = torch::tensor(label, torch::kInt64).slice(0, 0, episodes).clone();
  set.target_class.resize(episodes);
  return set;
}

nlohmann::json score_json(const ProbeScore& s) {
  double low = 0, high = 0;
  wilson_interval(static_cast<int>(s.correct), static_cast<int>(s.total), &low, &high);
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [target, counts] : s.per_class)
    per[target] = {{"correct", counts.first},
                   {"total", counts.second},
                   {"accuracy", counts.second ? static_cast<double>(counts.first) / counts.second : 0.0}};
  return {{"correct", s.correct}, {"total", s.total}, {"accuracy", s.accuracy()},
          {"ci95", {low, high}},  {"per_target", per}};
}

}  // namespace

std::string probe_result_json(const ProbeRunOptions& o, const ProbeRunResult& r) {
  nlohmann::json j{{"encoder", o.encoder},
                   {"encoder_checkpoint", o.encoder_checkpoint},
                   {"difficulty", o.difficulty},
                   {"scenario", o.scenario},
                   {"seed", o.seed},
                   {"episodes", {{"fit", o.fit_episodes}, {"heldout", o.heldout_episodes}, {"zsl", o.zsl_episodes}}},
                   {"epochs", o.probe.epochs},
                   {"batch", o.probe.batch},
                   {"lr", o.probe.lr},
                   {"frame_width", r.frame_width},
                   {"frame_height", r.frame_height},
                   {"slots", r.slots},
                   {"chance", r.slots ? 1.0 / static_cast<double>(r.slots) : 0.0},
                   {"losses", r.losses},
                   {"fit", score_json(r.fit)},
                   {"heldout", score_json(r.heldout)},
                   {"zsl", score_json(r.zsl)}};
  if (r.spread.dims > 0)
    j["latent_spread"] = {{"dims", r.spread.dims},
                          {"active", r.spread.active},
                          {"min_std", r.spread.min_std},
                          {"min_active_std", r.spread.min_active_std},
                          {"max_std", r.spread.max_std}};
  return j.dump(1);
}

ProbeRunResult run_slot_probe(Client& client, const ProbeRunOptions& o) {
  init_torch_runtime(0);
  const bool conv = o.encoder == "conv";
  if (!conv && o.encoder != "latent")
    throw std::invalid_argument("probe: --encoder must be latent or conv, got '" + o.encoder + "'");
  if (!conv && o.encoder_checkpoint.empty())
    throw std::invalid_argument("probe needs --encoder-ckpt (a train-draw checkpoint), or --encoder conv");
  if (!conv && (o.conv_width != 0 || o.conv_height != 0))
    throw std::invalid_argument("probe: --width/--height (" + std::to_string(o.conv_width) + "x" +
                                std::to_string(o.conv_height) +
                                ") are for --encoder conv; a latent probe sees its checkpoint's frame size");
  if (o.conv_width < 0 || o.conv_height < 0)
    throw std::invalid_argument("probe: frame size " + std::to_string(o.conv_width) + "x" +
                                std::to_string(o.conv_height) + " (0 takes the conv policy's own)");
  if (conv && !o.encoder_checkpoint.empty())
    throw std::invalid_argument("probe: --encoder conv learns from the pixels; it takes no --encoder-ckpt (got " +
                                o.encoder_checkpoint + ")");
  if (o.fit_episodes <= 0 || o.heldout_episodes <= 0 || o.zsl_episodes <= 0 || o.envs <= 0)
    throw std::invalid_argument("probe: episodes (fit " + std::to_string(o.fit_episodes) + ", held-out " +
                                std::to_string(o.heldout_episodes) + ", zsl " + std::to_string(o.zsl_episodes) +
                                ") and envs (" + std::to_string(o.envs) + ") must be > 0");
  std::unique_ptr<Encoder> encoder;
  if (!conv) encoder = std::make_unique<Encoder>(o.encoder_checkpoint);
  const Vocabulary vocab = Vocabulary::from_instructions(train_instructions(""));
  InstructionTable table(&vocab);
  const PolicyConfig policy_default;
  const int conv_width = o.conv_width > 0 ? o.conv_width : static_cast<int>(policy_default.frame_width);
  const int conv_height = o.conv_height > 0 ? o.conv_height : static_cast<int>(policy_default.frame_height);
  const int width = conv ? conv_width : static_cast<int>(encoder->config().width);
  const int height = conv ? conv_height : static_cast<int>(encoder->config().height);
  auto frames_of = [&](const std::string& split, uint64_t seed, int episodes, int64_t* slots) {
    return first_frames(client, encoder.get(), table,
                        env_options(o.scenario, o.difficulty, split, width, height, seed, 0.0), episodes, o.envs,
                        slots);
  };
  ProbeRunResult r;
  r.frame_width = width;
  r.frame_height = height;
  // Three disjoint seed ranges: the held-out and zero-shot layouts are never fitted.
  const ProbeSet fit = frames_of("train", o.seed, o.fit_episodes, &r.slots);
  const ProbeSet heldout = frames_of("train", o.seed + 1000000007ull, o.heldout_episodes, &r.slots);
  const ProbeSet zsl = frames_of("test", o.seed + 2000000014ull, o.zsl_episodes, &r.slots);
  if (!conv && fit.size() >= 2) r.spread = latent_spread(fit.features);
  SlotProbe probe = conv ? SlotProbe::for_frames(table.tokens(), table.lengths(), vocab.size(), height, width,
                                                 r.slots, o.seed)
                         : SlotProbe(table.tokens(), table.lengths(), vocab.size(), encoder->latent_dim(), r.slots,
                                     o.seed);
  r.losses = probe.fit(fit, o.probe);
  r.fit = probe.score(fit);
  r.heldout = probe.score(heldout);
  r.zsl = probe.score(zsl);
  return r;
}

}  // namespace langground::trainer
