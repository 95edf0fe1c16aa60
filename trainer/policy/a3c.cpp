#include "trainer/policy/a3c.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <nlohmann/json.hpp>
#include <thread>
#include <torch/torch.h>

#include "trainer/encoder.h"
#include "trainer/output_dir.h"
#include "trainer/policy/actor_critic_loss.h"
#include "trainer/policy/gae.h"
#include "trainer/policy/observation.h"
#include "trainer/policy/run_record.h"
#include "trainer/policy/train_log.h"
#include "trainer/policy/update_rounds.h"

namespace langground::trainer {

using nlohmann::json;

namespace {

uint64_t mix_seed(uint64_t seed, uint64_t a, uint64_t b) {
  // splitmix64 over the three values: distinct, well-spread streams per (worker, segment).
  uint64_t z = seed ^ (a * 0x9E3779B97F4A7C15ull) ^ (b * 0xBF58476D1CE4E5B9ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct EpisodeRecord {
  double reward;
  bool success;
};

// What a replay needs to run a rollout's forward pass again under newer weights.
struct StepInputs {
  at::Tensor features, ids, steps, actions, mask;  // mask [E, 1]: 0 where the step ended an episode
  at::Tensor target_labels;  // [E], with a target head's loss only
};

// The recurrent state carried past a step: zeroed where the episode ended.
RecurrentState carried_state(const RecurrentState& next, const at::Tensor& mask) { return {next.h * mask, next.c * mask}; }

}  // namespace

struct A3CTrainer::Impl {
  A3CConfig cfg;
  PolicyBundle bundle;
  std::shared_ptr<const Encoder> encoder;
  std::unique_ptr<torch::optim::Optimizer> opt;
  std::mutex mu;  // shared gradients, the optimizer step, counters, the log
  std::atomic<int64_t> env_steps{0};
  // Env steps promised to rollouts begun (env_steps counts those finished). A worker claims its
  // rollout's steps before it starts, so concurrent workers never overshoot total_steps by
  // rollouts the others were already running: a run ends at total_steps rounded up to a rollout.
  std::atomic<int64_t> steps_claimed{0};
  std::atomic<bool> stop{false};
  bool interrupted = false;
  std::unique_ptr<UpdateRounds> rounds;  // update_order == "rounds" only
  std::vector<int64_t> worker_updates;
  std::deque<EpisodeRecord> recent;  // last kRecent finished episodes
  static constexpr size_t kRecent = 200;
  // Mean per-step policy entropy (nats) of the updates since the last log row: how much the
  // sampling policy still explores (ln num_actions is uniform, 0 deterministic).
  double entropy_sum = 0;
  int64_t entropy_updates = 0;
  // The target head's hits over its steps since the last progress line (target_coef > 0 only).
  int64_t target_correct = 0, target_steps = 0;
  std::chrono::steady_clock::time_point started;
  double wall_before = 0;
  std::exception_ptr failure;

  std::string path(const std::string& name) const { return cfg.out_dir + "/" + name; }

  void make_optimizer() {
    auto params = bundle.net->parameters();
    for (auto& p : params) p.mutable_grad() = torch::zeros_like(p);
    if (cfg.optimizer == "adam") {
      opt = std::make_unique<torch::optim::Adam>(params, torch::optim::AdamOptions(cfg.lr));
      // Materialise Adam's state before workers start (its lazy creation is not thread-safe):
      // with zero gradients the step moves nothing but allocates the moments. It counts as a
      // step, though: set back to 0, so the first real update is Adam's first (a full lr step,
      // not 0.74 lr with the bias corrections one step behind).
      opt->step();
      for (auto& entry : opt->state()) static_cast<torch::optim::AdamParamState&>(*entry.second).step(0);
    } else {
      opt = std::make_unique<torch::optim::SGD>(params, torch::optim::SGDOptions(cfg.lr));
    }
  }

  double wall() const {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }

  void checkpoint_locked() {
    if (cfg.out_dir.empty()) return;
    bundle.counters.env_steps = env_steps.load();
    bundle.counters.wall_seconds = wall();
    save_training_checkpoint(path("policy.pt"), bundle, opt.get(), cfg.optimizer, worker_updates);
  }

  // Copies a worker's gradients into the shared model and takes one optimizer step. Holds `mu`.
  void apply_gradients_locked(const std::vector<at::Tensor>& local_params, std::vector<at::Tensor>& shared_params) {
    for (size_t i = 0; i < shared_params.size(); ++i) {
      if (local_params[i].grad().defined()) shared_params[i].mutable_grad().copy_(local_params[i].grad());
      else shared_params[i].mutable_grad().zero_();
    }
    if (cfg.lr_schedule != "constant")
      for (auto& group : opt->param_groups()) group.options().set_lr(learning_rate_at(cfg, env_steps.load()));
    opt->step();
  }

  // Backpropagates one pass's loss through the worker's model and clips its gradients.
  void backward_clipped(PolicyNet& local, const std::vector<at::Tensor>& local_params, const at::Tensor& loss) const {
    loss.backward();
    local.finish_backward();
    const double norm = torch::nn::utils::clip_grad_norm_(local_params, cfg.grad_clip);
    // Clipping cannot tame a NaN or an infinity, and one update would carry it into the shared
    // weights and Adam's moments (and the next checkpoint over the last good one).
    if (!std::isfinite(norm))
      throw std::runtime_error("A3C: a gradient norm of " + std::to_string(norm) + " (loss " +
                               std::to_string(loss.item<double>()) +
                               "); the update is dropped and the weights before it are kept");
  }

  // The rollout's loss: the actor-critic terms, and the target head's when it learns.
  at::Tensor rollout_loss(const RolloutTerms::Stacked& t, const at::Tensor& old_logp, const at::Tensor& advantages,
                          const at::Tensor& returns) const {
    at::Tensor loss = actor_critic_loss(t.logp_taken, old_logp, t.entropy, t.values, advantages, returns, loss_weights());
    if (cfg.target_coef > 0) loss = loss + target_head_loss(t.target_nll, cfg.target_coef);
    return loss;
  }

  // One replay of a stored rollout under the shared model's current weights, applied to it: the
  // rollout's actions, advantages and returns, the policy term clipped against old_logp (the
  // log-probabilities the actions were sampled with).
  void replay(PolicyNet& local, const std::vector<at::Tensor>& local_params, std::vector<at::Tensor>& shared_params,
              const InstructionTable& table, const std::vector<StepInputs>& inputs, const RecurrentState& start,
              const at::Tensor& old_logp, const at::Tensor& advantages, const at::Tensor& returns) {
    copy_parameters(local, *bundle.net);
    local.zero_grad();
    const at::Tensor ins = local.embed_instructions(table.tokens(), table.lengths());
    RecurrentState s = start;
    RolloutTerms terms;
    local.begin_rollout(static_cast<int64_t>(inputs.size()), old_logp.size(1));
    for (const StepInputs& in : inputs) {
      PolicyStep out = local.step(in.features, ins.index_select(0, in.ids), in.steps, s);
      terms.add(torch::log_softmax(out.logits, 1), in.actions, out.value);
      if (cfg.target_coef > 0) terms.add_target(out.target_logits, in.target_labels);
      s = carried_state(out.next, in.mask);
    }
    backward_clipped(local, local_params, rollout_loss(terms.stack(), old_logp, advantages, returns));
    std::lock_guard<std::mutex> lock(mu);
    apply_gradients_locked(local_params, shared_params);
  }

  ActorCriticWeights loss_weights() const { return {cfg.entropy_coef, cfg.value_coef, cfg.ratio_clip}; }

  // Whether two encoder paths may name the same latent: equal, or files with the same bytes. The
  // checkpoint records the path as given, relative to where training ran, so one that cannot be
  // opened from here is left to train-policy's check of run.json's fingerprint.
  static bool same_encoder(const std::string& a, const std::string& b) {
    if (a == b) return true;
    if (a.empty() || b.empty()) return false;
    if (!std::filesystem::exists(a) || !std::filesystem::exists(b)) return true;
    return file_fingerprint(a) == file_fingerprint(b);
  }

  // Continues from DIR/policy.pt: weights, counters, the optimizer's state (when it is the same
  // kind) and each worker's place in its reseeding schedule.
  void resume() {
    TrainingCheckpoint prev = load_training_checkpoint(path("policy.pt"));
    if (prev.bundle.net->config().to_json() != bundle.net->config().to_json())
      throw std::runtime_error("cannot resume from '" + path("policy.pt") + "': it holds a different policy (" +
                               prev.bundle.net->config().to_json() + ")");
    // Same sizes are not the same task: a swapped word moves embedding rows to other words.
    if (prev.bundle.vocab.words() != bundle.vocab.words())
      throw std::runtime_error("cannot resume from '" + path("policy.pt") + "': its vocabulary (" +
                               std::to_string(prev.bundle.vocab.size()) +
                               " entries with padding) is not this run's; another instruction set needs a new --out "
                               "(with --init-policy to start from these weights)");
    if (!same_encoder(prev.bundle.encoder_checkpoint, bundle.encoder_checkpoint))
      throw std::runtime_error("cannot resume from '" + path("policy.pt") + "': it learned from the encoder '" +
                               prev.bundle.encoder_checkpoint + "', this run reads '" + bundle.encoder_checkpoint +
                               "', another file; another latent needs a new --out (with --init-policy)");
    copy_parameters(*bundle.net, *prev.bundle.net);
    bundle.counters = prev.bundle.counters;
    // The archive brings its learning rate back; this run's --lr wins (a lower rate to finish a
    // run is the usual reason to resume with another one), as config.json records.
    if (prev.restore_optimizer(*opt, cfg.optimizer))
      for (auto& group : opt->param_groups()) group.options().set_lr(cfg.lr);
    if (static_cast<int>(prev.worker_updates.size()) == cfg.workers) {
      worker_updates = prev.worker_updates;
    } else if (!prev.worker_updates.empty()) {
      // Another worker count: every worker starts at the segment after the furthest one reached,
      // so none goes through a segment's env seeds again from the start of the run.
      const int64_t hi = *std::max_element(prev.worker_updates.begin(), prev.worker_updates.end());
      std::fill(worker_updates.begin(), worker_updates.end(),
                (hi + cfg.segment_updates - 1) / cfg.segment_updates * cfg.segment_updates);
    }
    if (!cfg.quiet)
      std::printf("resuming from %s at %lld env steps, lr %g (%s)\n", path("policy.pt").c_str(),
                  static_cast<long long>(bundle.counters.env_steps), cfg.lr, cfg.lr_schedule.c_str());
  }

  // DIR/config.json: this run's settings (a resumed run records the settings it goes on with).
  void write_run_config() const {
    std::ofstream(path("config.json")) << json{{"a3c", json::parse(cfg.to_json())},
                                               {"policy", json::parse(bundle.net->config().to_json())},
                                               {"encoder_checkpoint", bundle.encoder_checkpoint}}
                                              .dump(1)
                                       << "\n";
  }

  // Rounds from this run's first update to the budget. Workers whose counts differ (a checkpoint
  // of an asynchronous or interrupted run) all restart at the next segment, so that they reach
  // every segment boundary in the same round from here on.
  void start_rounds() {
    const int64_t rollout_steps = static_cast<int64_t>(cfg.rollout) * cfg.envs_per_worker;
    const int64_t left = std::max<int64_t>(0, cfg.total_steps - env_steps.load());
    const int64_t first = bundle.counters.updates;
    rounds = std::make_unique<UpdateRounds>(cfg.workers, first, first + (left + rollout_steps - 1) / rollout_steps);
    const auto [lo, hi] = std::minmax_element(worker_updates.begin(), worker_updates.end());
    if (*lo != *hi) {
      const int64_t next_segment = (*hi + cfg.segment_updates - 1) / cfg.segment_updates * cfg.segment_updates;
      std::fill(worker_updates.begin(), worker_updates.end(), next_segment);
    }
  }

  void run_worker(int w, EnvBatch& envs);
};

A3CTrainer::A3CTrainer(const A3CConfig& config, PolicyBundle bundle, std::shared_ptr<const Encoder> encoder)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->cfg = config;
  impl_->bundle = std::move(bundle);
  impl_->encoder = std::move(encoder);
  if (!impl_->bundle.net) throw std::invalid_argument("A3CTrainer: no policy network");
  if (config.target_coef > 0 && impl_->bundle.net->config().target_slots == 0)
    throw std::invalid_argument("A3CTrainer: target_coef = " + std::to_string(config.target_coef) +
                                " needs a policy with a target head (PolicyConfig::target_slots > 0)");
  if (impl_->bundle.net->config().uses_latent() && !impl_->encoder)
    throw std::invalid_argument("A3CTrainer: the " + impl_->bundle.net->config().encoder +
                                " policy needs a representation checkpoint (--encoder-ckpt)");
}

A3CTrainer::~A3CTrainer() = default;
const PolicyBundle& A3CTrainer::bundle() const { return impl_->bundle; }
bool A3CTrainer::interrupted() const { return impl_->interrupted; }

void A3CTrainer::Impl::run_worker(int w, EnvBatch& envs) {
  at::globalContext().setFlushDenormal(true);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(cfg.threads_per_worker > 0 ? cfg.threads_per_worker : std::max(1, cores / cfg.workers));
  const PolicyConfig& pc = bundle.net->config();
  auto local = make_policy(pc);
  auto shared_params = bundle.net->parameters();
  auto local_params = local->parameters();
  InstructionTable table(&bundle.vocab);
  const int64_t E = static_cast<int64_t>(envs.size());
  const int T = cfg.rollout;
  if (rounds && E != cfg.envs_per_worker)  // the rounds' budget counts envs_per_worker per update
    throw std::invalid_argument("A3C: worker " + std::to_string(w) + " has " + std::to_string(E) +
                                " envs where envs_per_worker = " + std::to_string(cfg.envs_per_worker));

  std::vector<float> rewards(T * E), values(T * E), returns(T * E), advantages(T * E);
  std::vector<uint8_t> dones(T * E);
  std::vector<int> actions(E);
  std::vector<double> episode_return(E, 0.0);
  std::vector<EpisodeRecord> finished;
  const std::vector<StepResult>* obs = nullptr;
  // The features of *obs: each observation is encoded once, and the features of a step's result
  // serve the next step, the bootstrap and the next rollout's first step.
  at::Tensor feats;
  RecurrentState state;
  at::Generator gen = at::detail::createCPUGenerator(0);
  int64_t segment = -1;

  for (int64_t round = 0;; ++round) {
    if (rounds) {
      std::unique_lock<std::mutex> lock(mu);
      if (!rounds->begin(lock, w, round, stop)) break;
    } else if (stop.load()) {
      break;
    }
    const int64_t my_updates = worker_updates[w];
    if (my_updates / cfg.segment_updates != segment) {  // a new segment: reseed everything
      segment = my_updates / cfg.segment_updates;
      // In rounds every worker reaches the boundary in the same round, before its first update
      // is applied: worker 0's checkpoint holds exactly the weights all of them start from.
      if (my_updates > 0 && my_updates % cfg.segment_updates == 0 && (!rounds || w == 0)) {
        std::lock_guard<std::mutex> lock(mu);
        checkpoint_locked();
      }
      // A start inside a segment (a run extended past the budget it ended at between two
      // checkpoints) cannot pick the streams up where they stood; fresh ones for the rest of the
      // segment, rather than its start again, keep it from replaying the layouts it learned on.
      const uint64_t stream = my_updates % cfg.segment_updates == 0
                                  ? static_cast<uint64_t>(segment)
                                  : mix_seed(static_cast<uint64_t>(segment), 0x5EED, static_cast<uint64_t>(my_updates));
      obs = &envs.reset(mix_seed(cfg.seed, w + 1, stream));
      feats = policy_features(*obs, encoder.get());
      gen = at::detail::createCPUGenerator(mix_seed(cfg.seed, w + 101, stream));
      state = local->initial_state(E);
      std::fill(episode_return.begin(), episode_return.end(), 0.0);
      // Row order changes the GRU's batched arithmetic in the last bits: rebuild the table so a
      // resumed segment sees the same rows in the same order.
      table = InstructionTable(&bundle.vocab);
    }
    if (!rounds && steps_claimed.fetch_add(T * E) >= cfg.total_steps) break;

    // Unlocked: in rounds no update runs while workers copy; asynchronously another worker's step
    // may land mid-copy, the stale mix of weights A3C tolerates by design (as Hogwild does).
    copy_parameters(*local, *bundle.net);
    if (rounds) {
      std::unique_lock<std::mutex> lock(mu);
      rounds->weights_copied(lock);
    }
    local->zero_grad();
    auto id_of = [&](const std::vector<StepResult>& batch) {
      auto ids = torch::empty({E}, torch::kInt64);
      auto steps = torch::empty({E}, torch::kInt64);
      for (int64_t e = 0; e < E; ++e) {
        ids[e] = table.id(batch[e].observation.instruction);
        steps[e] = static_cast<int64_t>(batch[e].observation.step);
      }
      return std::make_pair(ids, steps);
    };
    std::vector<StepInputs> inputs;
    const bool replays = cfg.rollout_epochs > 1;
    const RecurrentState rollout_start = state;
    auto [ids, steps] = id_of(*obs);
    at::Tensor ins_all = local->embed_instructions(table.tokens(), table.lengths());
    RolloutTerms terms;
    finished.clear();
    local->begin_rollout(T, E);
    for (int t = 0; t < T; ++t) {
      if (ins_all.size(0) < table.size()) ins_all = local->embed_instructions(table.tokens(), table.lengths());
      PolicyStep out = local->step(feats, ins_all.index_select(0, ids), steps, state);
      at::Tensor logp = torch::log_softmax(out.logits, 1);
      at::Tensor a = torch::multinomial(logp.detach().exp(), 1, false, gen);
      terms.add(logp, a, out.value);
      at::Tensor labels;
      if (cfg.target_coef > 0) {
        labels = target_slot_labels(*obs, pc.target_slots);  // *obs: the results this step's input came from
        terms.add_target(out.target_logits, labels);
      }
      auto acc = a.accessor<int64_t, 2>();
      for (int64_t e = 0; e < E; ++e) actions[e] = static_cast<int>(acc[e][0]);
      obs = &envs.step(actions);
      auto mask = torch::ones({E, 1});
      for (int64_t e = 0; e < E; ++e) {
        const StepResult& r = (*obs)[e];
        rewards[t * E + e] = static_cast<float>(r.reward);
        dones[t * E + e] = r.done();
        episode_return[e] += r.reward;
        if (r.done()) {
          mask[e][0] = 0.0f;
          finished.push_back({episode_return[e], r.info.success});
          episode_return[e] = 0.0;
        }
      }
      if (replays) inputs.push_back({feats, ids, steps, a, mask, labels});
      state = carried_state(out.next, mask);
      std::tie(ids, steps) = id_of(*obs);
      feats = policy_features(*obs, encoder.get());
    }
    // Bootstrap from the value of the state after the rollout.
    at::Tensor bootstrap;
    {
      torch::NoGradGuard ng;
      if (ins_all.size(0) < table.size()) ins_all = local->embed_instructions(table.tokens(), table.lengths());
      bootstrap = local->step(feats, ins_all.index_select(0, ids), steps, state).value;
    }
    const RolloutTerms::Stacked rollout = terms.stack();  // [T, E] each
    {
      auto vd = rollout.values.detach().contiguous();
      std::memcpy(values.data(), vd.data_ptr<float>(), sizeof(float) * T * E);
    }
    auto boot = bootstrap.contiguous();
    for (int64_t e = 0; e < E; ++e)
      compute_gae(rewards.data() + e, values.data() + e, dones.data() + e, T, E, boot.data_ptr<float>()[e],
                  static_cast<float>(cfg.gamma), static_cast<float>(cfg.tau), returns.data() + e,
                  advantages.data() + e);
    at::Tensor R = torch::from_blob(returns.data(), {T, E}).clone();
    at::Tensor A = torch::from_blob(advantages.data(), {T, E}).clone();
    backward_clipped(*local, local_params, rollout_loss(rollout, at::Tensor(), A, R));
    state = {state.h.detach(), state.c.detach()};  // truncated backpropagation through time
    const double mean_entropy = rollout.entropy.detach().mean().item<double>();
    {
      std::unique_lock<std::mutex> lock(mu);
      if (rounds && !rounds->wait_turn(lock, w, round)) break;
      entropy_sum += mean_entropy;
      ++entropy_updates;
      if (cfg.target_coef > 0) target_correct += rollout.target_correct, target_steps += T * E;
      apply_gradients_locked(local_params, shared_params);
      // Counted with the update, so the next one (in rounds: the next worker's) sees its steps.
      ++worker_updates[w];
      ++bundle.counters.updates;
      env_steps += T * E;
      for (const EpisodeRecord& r : finished) {
        ++bundle.counters.episodes;
        bundle.counters.successes += r.success;
        recent.push_back(r);
        if (recent.size() > kRecent) recent.pop_front();
      }
    }
    // In rounds the replays are applied within this worker's turn, which ends after them.
    const at::Tensor old_logp = rollout.logp_taken.detach();
    for (int pass = 1; pass < cfg.rollout_epochs && (rounds || !stop.load()); ++pass)
      replay(*local, local_params, shared_params, table, inputs, rollout_start, old_logp, A, R);
    if (rounds) {
      std::unique_lock<std::mutex> lock(mu);
      rounds->applied(lock);
    }
  }
}

TrainCounters A3CTrainer::train(const EnvBatchFactory& make_envs) {
  Impl& m = *impl_;
  const A3CConfig& cfg = m.cfg;
  m.stop = false;
  m.interrupted = false;
  m.worker_updates.assign(cfg.workers, 0);
  m.make_optimizer();
  if (!cfg.out_dir.empty()) {
    ensure_output_dir(cfg.out_dir, "run");
    if (std::filesystem::exists(m.path("policy.pt"))) m.resume();
    m.write_run_config();
  }
  m.env_steps = m.bundle.counters.env_steps;
  m.steps_claimed = m.env_steps.load();
  m.rounds.reset();
  if (cfg.update_order == "rounds") m.start_rounds();
  m.wall_before = m.bundle.counters.wall_seconds;
  m.started = std::chrono::steady_clock::now();

  std::vector<std::unique_ptr<EnvBatch>> batches;
  for (int w = 0; w < cfg.workers; ++w) batches.push_back(make_envs(w));
  std::unique_ptr<TrainLogWriter> log;
  if (!cfg.out_dir.empty()) log = std::make_unique<TrainLogWriter>(m.path("train_log.csv"), m.bundle.counters.env_steps);
  std::vector<std::thread> threads;
  for (int w = 0; w < cfg.workers; ++w)
    threads.emplace_back([&, w] {
      try {
        m.run_worker(w, *batches[w]);
      } catch (...) {
        std::unique_lock<std::mutex> lock(m.mu);
        if (!m.failure) m.failure = std::current_exception();
        m.stop = true;
        if (m.rounds) m.rounds->fail(lock);
      }
    });
  // Progress: a line to stdout and a row to the CSV every log_every_s, until the workers finish.
  const int64_t first_steps = m.env_steps.load();
  const double first_wall = m.wall();
  int64_t last_steps = first_steps;
  double last_wall = first_wall;
  // The final call adds a row only if the run moved since the last one (else its rate and
  // entropy would read 0) and prints the rate over this whole run.
  auto report = [&](bool final_row) {
    std::lock_guard<std::mutex> lock(m.mu);
    double reward = 0, acc = 0;
    for (const EpisodeRecord& r : m.recent) reward += r.reward, acc += r.success;
    if (!m.recent.empty()) reward /= m.recent.size(), acc /= m.recent.size();
    const double entropy = m.entropy_updates ? m.entropy_sum / m.entropy_updates : 0.0;
    m.entropy_sum = 0;
    m.entropy_updates = 0;
    // The target head's accuracy over the same updates, for the progress line (not the CSV's schema).
    char target[48] = "";
    if (m.target_steps > 0)
      std::snprintf(target, sizeof target, " | target %.3f", static_cast<double>(m.target_correct) / m.target_steps);
    m.target_correct = m.target_steps = 0;
    const double now = m.wall();
    const int64_t steps = m.env_steps.load();
    const bool moved = steps != last_steps;
    const double rate = (steps - last_steps) / std::max(1e-9, now - last_wall);
    last_steps = steps;
    last_wall = now;
    // No episode has finished in this run yet (its first seconds): a 0 there is no accuracy.
    if (log && (moved || !final_row) && !m.recent.empty())
      log->append({now, steps, m.bundle.counters.updates, m.bundle.counters.episodes, reward, acc, rate, entropy});
    if (cfg.quiet) return;
    if (final_row && first_steps >= cfg.total_steps) {
      // A rerun of a finished run: say so, rather than "0 steps/s over this run".
      std::printf("done: the run already holds %lld env steps, at or past the budget of %lld; nothing to train "
                  "(to extend it, pass a larger --steps)\n",
                  static_cast<long long>(steps), static_cast<long long>(cfg.total_steps));
    } else if (final_row) {
      std::printf("done: %lld/%lld env steps | %.0f steps/s over this run | %lld episodes | last %zu: reward %.3f, "
                  "success %.2f\n",
                  static_cast<long long>(steps), static_cast<long long>(cfg.total_steps),
                  (steps - first_steps) / std::max(1e-9, now - first_wall),
                  static_cast<long long>(m.bundle.counters.episodes), m.recent.size(), reward, acc);
    } else {
      const double eta = rate > 0 ? (cfg.total_steps - steps) / rate : 0;
      std::printf("%lld/%lld env steps | %.0f steps/s | %lld episodes | last %zu: reward %.3f, success %.2f | "
                  "entropy %.3f%s | ETA %.0fs\n",
                  static_cast<long long>(steps), static_cast<long long>(cfg.total_steps), rate,
                  static_cast<long long>(m.bundle.counters.episodes), m.recent.size(), reward, acc, entropy, target,
                  std::max(0.0, eta));
    }
    std::fflush(stdout);
  };
  std::atomic<bool> workers_done{false};
  std::thread reporter([&] {
    auto next = std::chrono::steady_clock::now() + std::chrono::duration<double>(cfg.log_every_s);
    while (!workers_done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (cfg.interrupt && cfg.interrupt->load() && !m.stop.load()) {
        std::lock_guard<std::mutex> lock(m.mu);
        m.interrupted = true;  // until the workers are in: the rollouts under way may finish the budget
        m.stop = true;
      }
      if (std::chrono::steady_clock::now() >= next) {
        report(false);
        next += std::chrono::duration<double>(cfg.log_every_s);
      }
    }
  });
  for (auto& t : threads) t.join();
  workers_done = true;
  reporter.join();
  m.interrupted = m.interrupted && m.env_steps.load() < cfg.total_steps;
  if (m.failure) {
    // Each update landed whole with its counters, under the lock: keep what was learned before
    // the error (up to a segment's updates per worker), as an interrupt does, then report it.
    log.reset();
    std::lock_guard<std::mutex> lock(m.mu);
    try {
      m.checkpoint_locked();
      if (!cfg.quiet && !cfg.out_dir.empty())
        std::printf("a worker failed: checkpoint written at %lld env steps; rerun the command to resume\n",
                    static_cast<long long>(m.env_steps.load()));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "a worker failed, and so did writing the checkpoint: %s\n", e.what());
    }
    std::rethrow_exception(m.failure);
  }
  report(true);
  log.reset();
  {
    std::lock_guard<std::mutex> lock(m.mu);
    m.checkpoint_locked();
  }
  m.bundle.counters.env_steps = m.env_steps.load();
  m.bundle.counters.wall_seconds = m.wall();
  return m.bundle.counters;
}

}  // namespace langground::trainer
