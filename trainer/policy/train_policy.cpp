// train-policy and eval as library calls (the commands parse flags and call these).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "server/sim/atomic_file.h"
#include "trainer/checkpoint.h"
#include "trainer/encoder.h"
#include "trainer/output_dir.h"
#include "trainer/policy/a3c.h"
#include "trainer/policy/policy_checkpoint.h"
#include "trainer/policy/policy_runs.h"
#include "trainer/policy/run_lock.h"
#include "trainer/policy/run_record.h"
#include "trainer/policy/scripted_agent.h"
#include "trainer/policy/sdk_env_batch.h"
#include "trainer/torch_runtime.h"

namespace langground::trainer {

namespace {

std::string fixed3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

std::string derived_label(const std::string& encoder, const std::string& ckpt) {
  if (encoder == "conv") return "A3C-GA";
  std::ostringstream m;
  const TrainProgress p = load_checkpoint(ckpt).progress;
  m << (encoder == "vae" ? "VAE" : "beta-DRAW") << ", beta = " << p.beta;
  if (p.kl_capacity > 0) m << ", KL capacity " << p.kl_capacity << " nats";
  return m.str();
}

// The checkpoint a run resumes (its own policy.pt), else the one it starts from (--init-policy):
// its config, and which of the two it is. None when neither exists yet.
struct PriorPolicy {
  PolicyConfig config;
  bool resumed = false;
};
std::optional<PriorPolicy> prior_policy(const TrainPolicyOptions& o) {
  const std::string own = o.out_dir + "/policy.pt";
  if (std::filesystem::exists(own)) return PriorPolicy{load_policy_checkpoint(own).net->config(), true};
  if (!o.init_policy.empty() && std::filesystem::exists(o.init_policy))
    return PriorPolicy{load_policy_checkpoint(o.init_policy).net->config(), false};
  return std::nullopt;
}

// The target head's size for a run that trains it (--target-coef > 0): one slot per object of the
// scenario's layouts. Refused, naming the flag, where that cannot work: a layout of fewer than two
// objects (nothing to tell apart), or a resume whose policy has no head (--init-policy into a new
// --out adds one) or one of another size (its weights would not fit).
int target_head_slots(Client& client, const EnvOptions& envs, const TrainPolicyOptions& o,
                      const std::optional<PriorPolicy>& prior) {
  const int slots = scenario_object_slots(client, envs);
  if (slots < 2)
    throw std::invalid_argument("--target-coef: the scenario '" + o.scenario + "' (" + o.difficulty + ") lays out " +
                                std::to_string(slots) + " object(s); a target head needs at least 2");
  if (!prior || !prior->resumed || prior->config.target_slots == slots) return slots;
  const std::string run = "--target-coef: the run in '" + o.out_dir + "' (resumed) has ";
  if (prior->config.target_slots == 0)
    throw std::invalid_argument(run + "no target head, and a resume cannot add one; start a new --out with " +
                                "--init-policy " + o.out_dir + "/policy.pt");
  throw std::invalid_argument(run + "a target head of " + std::to_string(prior->config.target_slots) +
                              " slots, but the scenario's layouts have " + std::to_string(slots) + " objects");
}

// What an eval result already at `path` covers: its episodes (0 when there is none or it cannot be
// read) and the checkpoint it evaluated (empty when it does not say).
struct RecordedResult {
  int episodes = 0;
  std::string policy_fingerprint;
};
RecordedResult recorded_result(const std::string& path) {
  RecordedResult r;
  if (path.empty()) return r;
  std::ifstream in(path);
  if (!in) return r;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return r;
  if (j.contains("episodes") && j.at("episodes").is_number_integer()) r.episodes = j.at("episodes").get<int>();
  if (j.contains("policy_fingerprint") && j.at("policy_fingerprint").is_string())
    r.policy_fingerprint = j.at("policy_fingerprint").get<std::string>();
  return r;
}

// The representation a latent policy was trained on, checked against it: the model kind and the
// latent size must be the policy's, and when the run's run.json (beside the policy) records the
// encoder's fingerprint, the file must be that one. The checkpoint's path is relative to where
// training ran, so a file of the same name from another run would otherwise be used silently.
std::shared_ptr<const Encoder> policy_encoder(const PolicyBundle& bundle, const std::string& policy_path) {
  const PolicyConfig& pc = bundle.net->config();
  const std::string& path = bundle.encoder_checkpoint;
  auto encoder = std::make_shared<const Encoder>(path);
  if (encoder->config().kind != pc.encoder || encoder->latent_dim() != pc.latent_dim)
    throw std::invalid_argument("policy " + policy_path + " reads a " + std::to_string(pc.latent_dim) + "-d " +
                                pc.encoder + " latent, but its encoder checkpoint '" + path + "' holds a " +
                                std::to_string(encoder->latent_dim()) + "-d " + encoder->config().kind + " model");
  const std::string run_json = std::filesystem::path(policy_path).parent_path().append("run.json").string();
  const std::optional<RunRecord> run = read_run_record(run_json);
  if (run && !run->encoder_fingerprint.empty()) {
    const std::string fingerprint = file_fingerprint(path);
    if (fingerprint != run->encoder_fingerprint)
      throw std::invalid_argument("encoder checkpoint '" + path + "' (fingerprint " + fingerprint +
                                  ") is not the one policy " + policy_path + " was trained on (" + run_json +
                                  " records " + run->encoder_fingerprint + "); run eval from the directory training ran in");
  }
  return encoder;
}

}  // namespace

double default_learning_rate(const std::string& encoder, const std::string& optimizer) {
  return encoder == "conv" && optimizer == "adam" ? 1e-4 : 1e-3;
}

int default_envs_per_worker(const std::string& encoder) { return encoder == "conv" ? 8 : 16; }

A3CConfig a3c_config(const TrainPolicyOptions& o) {
  A3CConfig cfg;
  cfg.workers = o.workers;
  cfg.envs_per_worker = o.envs_per_worker.value_or(default_envs_per_worker(o.encoder));
  cfg.rollout = o.rollout;
  cfg.threads_per_worker = o.threads_per_worker;
  cfg.tau = o.tau;
  cfg.rollout_epochs = o.rollout_epochs;
  cfg.ratio_clip = o.ratio_clip;
  cfg.target_coef = o.target_coef;
  cfg.update_order = o.update_order;
  cfg.lr = o.lr.value_or(default_learning_rate(o.encoder, o.optimizer));
  cfg.lr_schedule = o.lr_schedule;
  cfg.entropy_coef = o.entropy;
  cfg.optimizer = o.optimizer;
  cfg.total_steps = o.total_steps;
  cfg.seed = o.seed;
  cfg.out_dir = o.out_dir;
  cfg.log_every_s = o.log_every_s;
  cfg.interrupt = o.interrupt;
  return cfg;
}

bool train_policy(Client& client, const TrainPolicyOptions& o) {
  init_torch_runtime(0);
  if (o.out_dir.empty()) throw std::invalid_argument("train-policy needs an output directory (--out)");
  // Bad settings are named before anything is loaded or the run directory is made.
  A3CConfig cfg = a3c_config(o);
  cfg.validate();
  PolicyBundle bundle;
  bundle.vocab = Vocabulary::from_instructions(train_instructions(o.scenario_file));
  PolicyConfig pc;
  pc.encoder = o.encoder;
  pc.conv_precision = o.conv_precision;
  pc.vocab_size = bundle.vocab.size();
  std::shared_ptr<const Encoder> encoder;
  int width = 300, height = 168;
  if (pc.uses_latent()) {
    if (o.encoder_checkpoint.empty())
      throw std::invalid_argument("--encoder " + o.encoder + " needs --encoder-ckpt (a train-draw checkpoint)");
    encoder = std::make_shared<const Encoder>(o.encoder_checkpoint);
    if (encoder->config().kind != o.encoder)
      throw std::invalid_argument("--encoder " + o.encoder + " but '" + o.encoder_checkpoint + "' holds a " +
                                  encoder->config().kind + " model");
    pc.latent_dim = encoder->latent_dim();
    width = static_cast<int>(encoder->config().width);
    height = static_cast<int>(encoder->config().height);
    bundle.encoder_checkpoint = o.encoder_checkpoint;
  }
  // The checkpoint this run resumes, else the one it starts from: its architecture is kept where
  // this run does not set it, so its weights fit.
  const std::optional<PriorPolicy> prior = prior_policy(o);
  const EnvOptions train_envs = env_options(o.scenario, o.difficulty, "train", width, height, o.seed, o.living_reward);
  if (!pc.uses_latent()) {
    // The conv policy's time embedding has a row per step of the scenario's episodes (30 in the
    // benchmark; an edited scenario may run longer), the longest on any server the workers' envs
    // may land on. A prior checkpoint keeps its own when that covers the scenario's (rows past the
    // limit go unused); one that does not is refused when it is loaded.
    const int64_t scenario_steps = scenario_max_steps(client, train_envs);
    pc.max_steps = prior && prior->config.max_steps >= scenario_steps ? prior->config.max_steps : scenario_steps;
  }
  // The target head: sized to the scenario's layouts when this run trains it, else the prior's.
  if (prior) pc.target_slots = prior->config.target_slots;
  if (o.target_coef > 0) pc.target_slots = target_head_slots(client, train_envs, o, prior);
  torch::manual_seed(o.seed);  // LibTorch's initialisers draw from its default generator: --seed sets them
  bundle.net = make_policy(pc);
  int64_t init_steps = 0;
  if (!o.init_policy.empty()) {
    init_steps = warm_start_policy(bundle, o.init_policy);  // a resume below overrides these weights
    std::printf("train-policy: weights from %s (trained %lld env steps); fresh optimizer and counters\n",
                o.init_policy.c_str(), static_cast<long long>(init_steps));
  }
  const RunRecord record{o.label.empty() ? derived_label(o.encoder, o.encoder_checkpoint) : o.label,
                         o.encoder,
                         o.encoder_checkpoint,
                         pc.uses_latent() ? file_fingerprint(o.encoder_checkpoint) : "",
                         o.difficulty,
                         o.scenario,
                         o.scenario_file,
                         o.seed,
                         o.living_reward};
  std::string label = record.label;
  ensure_output_dir(o.out_dir, "run");
  const RunDirLock lock(o.out_dir);  // held until the run's last file is written
  // A resume goes on with the task and latent its run.json records, and keeps its label.
  if (std::filesystem::exists(o.out_dir + "/policy.pt"))
    if (const std::optional<RunRecord> recorded = read_run_record(o.out_dir + "/run.json")) {
      for (const std::string& note : check_resume(*recorded, record, o.out_dir))
        std::printf("train-policy: note: %s\n", note.c_str());
      if (o.label.empty() && !recorded->label.empty()) label = recorded->label;
    }
  // The run's description, read back by eval, report and a resume's checks: written before the
  // first checkpoint too, so that a run killed before its end is still checked when it resumes.
  auto write_run_json = [&](const TrainCounters& c) {
    nlohmann::json run = {{"label", label}, {"encoder", o.encoder}, {"encoder_checkpoint", o.encoder_checkpoint},
                          {"encoder_fingerprint", record.encoder_fingerprint}, {"difficulty", o.difficulty},
                          {"scenario", o.scenario}, {"scenario_file", o.scenario_file},
                          {"living_reward", o.living_reward}, {"seed", o.seed},
                          {"init_policy", o.init_policy}, {"init_policy_env_steps", init_steps},
                          {"env_steps", c.env_steps}, {"episodes", c.episodes}, {"wall_seconds", c.wall_seconds},
                          {"steps_per_second", c.env_steps / std::max(1e-9, c.wall_seconds)}};
    sim::write_file_atomically(o.out_dir + "/run.json", run.dump(1) + "\n");
  };
  // A fresh run writes its record; a resume keeps the one it was checked against (or, from a run
  // killed before it wrote one, gets one when it ends, after the trainer's own resume checks).
  if (!std::filesystem::exists(o.out_dir + "/policy.pt")) write_run_json(TrainCounters{});
  A3CTrainer trainer(cfg, bundle, encoder);
  auto factory = [&](int w) -> std::unique_ptr<EnvBatch> {
    const uint64_t seed = o.seed * 1000003ull + static_cast<uint64_t>(w) * cfg.envs_per_worker;
    return std::make_unique<SdkEnvBatch>(client, cfg.envs_per_worker,
                                         env_options(o.scenario, o.difficulty, "train", width, height, seed, o.living_reward));
  };
  std::printf("train-policy: %s on %s, %d workers x %d envs, %lld env steps, frames %dx%d\n", label.c_str(),
              o.difficulty.c_str(), o.workers, cfg.envs_per_worker, static_cast<long long>(o.total_steps), width, height);
  TrainCounters c = trainer.train(factory);
  write_run_json(c);
  std::printf("train-policy: %lld env steps in %.0f s (%.0f steps/s), %lld episodes, checkpoint %s/policy.pt\n",
              static_cast<long long>(c.env_steps), c.wall_seconds, c.env_steps / std::max(1e-9, c.wall_seconds),
              static_cast<long long>(c.episodes), o.out_dir.c_str());
  if (trainer.interrupted())
    std::printf("train-policy: interrupted before %lld env steps; rerun the same command to resume\n",
                static_cast<long long>(o.total_steps));
  return !trainer.interrupted();
}

EvalResult evaluate_policy(Client& client, const EvalOptions& o) {
  init_torch_runtime(0);
  if (o.split != "train" && o.split != "test") throw std::invalid_argument("--split " + o.split + ": expected train or test");
  PolicyBundle bundle;
  std::string policy_fingerprint;  // of the file loaded
  std::shared_ptr<const Encoder> encoder;
  int width = 300, height = 168;
  ActionChooser choose;
  std::vector<int> first_step_guess;  // a target head's, per env
  bool scores_head = false;
  auto in_range = [](const char* flag, int v, int lo, int hi) {
    if (v < lo || v > hi)
      throw std::invalid_argument(std::string(flag) + " " + std::to_string(v) + ": must be in [" + std::to_string(lo) +
                                  ", " + std::to_string(hi) + "]");
  };
  in_range("--episodes", o.episodes, 1, 1000000);
  in_range("--envs", o.envs, 1, 1024);
  in_range("--videos", o.videos, 0, 1000);
  // Only env 0's episodes are recorded (run_episodes), and it runs its share of the quota.
  const int env0_episodes = (o.episodes + o.envs - 1) / o.envs;
  if (o.videos > env0_episodes)
    throw std::invalid_argument("--videos " + std::to_string(o.videos) + ": videos are of env 0's episodes, and with --episodes " +
                                std::to_string(o.episodes) + " over --envs " + std::to_string(o.envs) + " it runs " +
                                std::to_string(env0_episodes) + "; ask for at most that many or fewer --envs");
  if (o.agent == "oracle") {
    // Its result would land in that policy's run directory, where report reads the policy's.
    if (!o.policy.empty())
      throw std::invalid_argument("--agent oracle walks by ground truth, not by --policy " + o.policy +
                                  ": leave --policy out");
    choose = oracle_actions;
    width = height = 64;
  } else if (o.agent == "policy") {
    if (o.policy.empty()) throw std::invalid_argument("eval needs --policy DIR/policy.pt (or --agent oracle)");
    TrainingCheckpoint loaded = load_training_checkpoint(o.policy);
    policy_fingerprint = loaded.fingerprint;
    bundle = std::move(loaded.bundle);
    if (bundle.net->config().uses_latent()) {
      encoder = policy_encoder(bundle, o.policy);
      width = static_cast<int>(encoder->config().width);
      height = static_cast<int>(encoder->config().height);
    }
    bundle.net->eval();
    scores_head = bundle.net->config().target_slots > 0;
    choose = greedy_policy(*bundle.net, bundle.vocab, encoder.get(), static_cast<size_t>(o.envs),
                           scores_head ? &first_step_guess : nullptr);
  } else {
    throw std::invalid_argument("--agent " + o.agent + ": expected policy or oracle");
  }
  // MT and ZSL draw their layouts from different streams: with one seed, the two splits would
  // place the correct object in the same slots episode by episode.
  const uint64_t seed = o.split == "test" ? o.seed ^ 0x9E3779B97F4A7C15ull : o.seed;
  if (!o.out.empty()) ensure_output_file_dir(o.out, "evaluation result");  // before the episodes, not after
  const EnvOptions eval_envs = env_options(o.scenario, o.difficulty, o.split, width, height, seed, 0.0);
  // A head trained on layouts of another size names slots these layouts do not number alike (asked
  // of one env before the batch's, so a server with room for just the batch still takes it).
  if (scores_head) {
    const int slots = scenario_object_slots(client, eval_envs), head = bundle.net->config().target_slots;
    if (slots != head) {
      std::printf("eval: the target head names %d slots and these layouts have %d objects: not scored\n", head, slots);
      scores_head = false;
    }
  }
  SdkEnvBatch envs(client, o.envs, eval_envs);
  if (bundle.net && !bundle.net->config().uses_latent() && envs.max_steps() > bundle.net->config().max_steps)
    throw std::invalid_argument("policy " + o.policy + " has a time embedding for episodes of " +
                                std::to_string(bundle.net->config().max_steps) + " steps; the scenario '" + o.scenario +
                                "' runs " + std::to_string(envs.max_steps()));
  std::unique_ptr<VideoRecorder> videos;
  StepRecorder record;
  if (o.videos > 0) {
    ensure_output_dir(o.video_dir, "video");
    videos = std::make_unique<VideoRecorder>(o.video_dir, o.videos);
    record = [&](const StepResult& b, int a, const StepResult& after) { (*videos)(b, a, after); };
  }
  EvalResult r = run_episodes(envs, o.episodes, seed, choose, record, scores_head ? &first_step_guess : nullptr);
  if (!policy_fingerprint.empty()) {
    r.policy_fingerprint = policy_fingerprint;
    r.policy_env_steps = bundle.counters.env_steps;
  }
  r.difficulty = o.difficulty;
  r.split = o.split;
  r.scenario = o.scenario;
  r.seed = o.seed;
  r.envs = o.envs;
  // A longer result of the same checkpoint stays; one of an earlier checkpoint (the run trained on
  // since) or of unknown origin is replaced whatever its length.
  const RecordedResult recorded = o.keep_longer_result ? recorded_result(o.out) : RecordedResult{};
  if (recorded.episodes > o.episodes && recorded.policy_fingerprint == r.policy_fingerprint) {
    std::printf("eval: %s holds a %d-episode result of this checkpoint, kept; this %d-episode one is not written "
                "(--out FILE to keep it)\n", o.out.c_str(), recorded.episodes, o.episodes);
  } else if (!o.out.empty()) {
    sim::write_file_atomically(o.out, r.to_json() + "\n");
    std::printf("written %s\n", o.out.c_str());
  }
  return r;
}

std::string describe(const EvalResult& r, const std::string& title, int lines) {
  std::ostringstream m;
  m << title << ": accuracy " << fixed3(r.accuracy) << " [95% CI " << fixed3(r.ci_low) << ", "
    << fixed3(r.ci_high) << "] over " << r.episodes << " episodes, mean reward " << fixed3(r.mean_reward)
    << ", mean length " << fixed3(r.mean_steps) << " steps; failures: " << r.wrong_object
    << " wrong object, " << r.timeouts << " out of time\n";
  if (r.target_head_correct >= 0)
    m << "target head: named the correct slot at the first step in " << r.target_head_correct << " of " << r.episodes
      << " episodes (" << fixed3(static_cast<double>(r.target_head_correct) / std::max(1, r.episodes)) << "), in "
      << r.target_head_correct_in_failures << " of the " << r.episodes - r.successes << " failures\n";
  std::vector<std::pair<double, std::string>> worst;
  for (const auto& [text, s] : r.per_instruction)
    worst.push_back({static_cast<double>(s.successes) / std::max(1, s.episodes), text});
  std::sort(worst.begin(), worst.end());
  for (int i = 0; i < lines && i < static_cast<int>(worst.size()); ++i) {
    const InstructionScore& s = r.per_instruction.at(worst[i].second);
    m << "  " << fixed3(worst[i].first) << "  (" << s.successes << "/" << s.episodes << ")  " << worst[i].second << "\n";
  }
  if (r.wrong_object > 0) {
    std::vector<std::pair<int, std::pair<std::string, std::string>>> pairs;
    for (const auto& [pair, count] : r.confusions) pairs.push_back({-count, pair});
    std::sort(pairs.begin(), pairs.end());
    m << "wrong object: " << r.wrong_nearest << " of " << r.wrong_object << " reached a nearest neighbour of the target ("
      << fixed3(r.wrong_nearest_chance) << " if the wrong object were drawn at random); most often (target -> reached):";
    for (int i = 0; i < lines && i < static_cast<int>(pairs.size()); ++i)
      m << (i ? ", " : " ") << pairs[i].second.first << " -> " << pairs[i].second.second << " " << -pairs[i].first;
    m << "\n";
  }
  return m.str();
}

}  // namespace langground::trainer
