// Env commands, on the worker threads (or inline on the receive thread for small steps).
#include "server/service/server_impl.h"

namespace langground::service {

EnvSession* Server::Impl::lookup(uint64_t env_id) {
  const int slot = slots_.slot_of(env_id);
  if (slot < 0) return nullptr;
  EnvSession* s = sessions_[slot].get();
  return (s && s->id == env_id) ? s : nullptr;
}

void Server::Impl::run_worker(int index) {
  Worker& w = *workers_[index];
  for (;;) {
    Task t = w.queue.pop();
    if (t.kind == Task::Kind::kStop) break;
    {
      std::lock_guard<std::mutex> running(w.exec);
      run_task(w, t, index);
    }
    w.queue.finish();
  }
  // Envs die on the thread that used them (a GL context is bound to it).
  for (size_t s = index; s < sessions_.size(); s += worker_count_) sessions_[s].reset();
}

void Server::Impl::run_task(Worker& w, Task& t, int index) {
  try {
    switch (t.kind) {
      case Task::Kind::kStep: do_step(w, t); break;
      case Task::Kind::kCreate: do_create(w, t); break;
      case Task::Kind::kClose:
      case Task::Kind::kReclaim: do_close(w, t); break;
      default: break;
    }
  } catch (const std::exception& e) {
    log_line(std::string("internal error in worker ") + std::to_string(index) + ": " + e.what());
    if (t.kind != Task::Kind::kReclaim)
      send_error(w.reply, t.client_id, t.seq, t.item, wire::REQUEST_STEP, t.env_id,
                 wire::ERROR_INTERNAL, env_text(t.env_id) + ": " + e.what(), t.request_id);
    if (t.kind == Task::Kind::kStep && t.batch_last) flush_batch(w, t);
  }
}

// Steps of small software-rendered frames take a few microseconds, less than handing them to an
// idle worker thread and waking it; such a step runs right here on the DDS receive thread when
// its worker has nothing queued or running (so the env's commands stay in order). Larger frames,
// GL envs (their context belongs to the worker thread) and busy workers go through the queue, so
// no request holds up the receive thread for long.
constexpr long kMaxInlinePixels = 320 * 180;

bool Server::Impl::try_step_inline(int worker, Task& t) {
  Worker& w = *workers_[worker];
  if (!w.queue.try_claim_idle()) return false;
  bool ran = false;
  {
    std::lock_guard<std::mutex> running(w.exec);
    const EnvSession* s = lookup(t.env_id);
    const bool small = s && s->renderer->backend() == render::Backend::kSoftware &&
                       static_cast<long>(s->renderer->width()) * s->renderer->height() <= kMaxInlinePixels;
    if (!s || small) {
      run_task(w, t, worker);
      ran = true;
    }
  }
  if (!ran) w.queue.push(std::move(t));
  w.queue.finish();  // the claim (after the push, so the worker never looks idle in between)
  return true;
}

// A batch sample stays well below the shared-memory message limit (4 MiB), so it never fragments.
constexpr size_t kMaxBatchBytes = 1u << 20;

void Server::Impl::do_step(Worker& w, Task& t) {
  if (t.batch_first) w.batch_count = w.batch_bytes = 0;
  const EnvSession* s = lookup(t.env_id);
  const size_t frame = s ? static_cast<size_t>(s->renderer->width()) * s->renderer->height() * 3 : 0;
  if (w.batch_count > 0 && w.batch_bytes + frame > kMaxBatchBytes) flush_batch(w, t);
  wire::Observation& obs = next_batch_slot(w, t);
  if (step_into(w, t, obs)) {
    ++w.batch_count;
    w.batch_bytes += frame;
  }
  if (t.batch_last) flush_batch(w, t);
}

// The observation a successful step writes into: the batch's main one, then more_obs[k]. The
// vectors only grow, so a steady batch size allocates nothing.
wire::Observation& Server::Impl::next_batch_slot(Worker& w, const Task& t) {
  wire::Reply& b = w.batch;
  if (w.batch_count == 0) return b.obs();
  const size_t k = w.batch_count - 1;
  if (b.more_obs().size() <= k) {
    b.more_obs().resize(k + 1);
    b.more_items().resize(k + 1);
    b.more_env_ids().resize(k + 1);
  }
  (void)t;
  return b.more_obs()[k];
}

void Server::Impl::flush_batch(Worker& w, const Task& t) {
  if (w.batch_count == 0) return;
  wire::Reply& b = w.batch;
  b.more_obs().resize(w.batch_count - 1);  // drops only what an earlier, larger batch left
  b.more_items().resize(w.batch_count - 1);
  b.more_env_ids().resize(w.batch_count - 1);
  send(b, t.request_id);
  w.batch_count = w.batch_bytes = 0;
}

// Runs one reset/step; on success fills `obs` (and the batch header or more_* entry) and returns
// true; on failure sends an error reply of its own and returns false.
bool Server::Impl::step_into(Worker& w, Task& t, wire::Observation& obs) {
  const wire::EnvCommand& c = t.cmd;
  auto fail = [&](wire::ErrorCode code, const std::string& msg) {
    send_error(w.reply, t.client_id, t.seq, t.item, wire::REQUEST_STEP, t.env_id, code, msg,
               t.request_id);
    return false;
  };
  EnvSession* s = lookup(t.env_id);
  if (!s)
    return fail(wire::ERROR_UNKNOWN_ENV,
                env_text(t.env_id) + " is not open on server '" + name_ +
                    "' (never created, closed, or reclaimed when its client's lease expired)");
  if (s->owner != t.client_id)
    return fail(wire::ERROR_NOT_OWNER, env_text(t.env_id) + " belongs to another client (not to client " +
                                           std::to_string(t.client_id) + ")");
  if (!c.reset()) {
    if (s->needs_reset)
      return fail(wire::ERROR_NOT_RESET, env_text(t.env_id) + ": step before the first reset");
    if (s->env.done()) {
      const auto& st = s->env.state();
      return fail(wire::ERROR_EPISODE_OVER,
                  env_text(t.env_id) + ": step after the episode ended (" +
                      (st.terminated ? "terminated" : "truncated") + " at step " +
                      std::to_string(st.step) + "); reset it first");
    }
    if (c.action() < 0 || c.action() >= sim::kNumActions)
      return fail(wire::ERROR_INVALID_ACTION,
                  env_text(t.env_id) + ": action " + std::to_string(c.action()) + " is outside [0, " +
                      std::to_string(sim::kNumActions) + ") (0 turn left, 1 turn right, 2 forward)");
  }
  if (w.batch_count == 0) {
    begin(w.batch, t.client_id, t.seq, t.item, wire::REQUEST_STEP, t.env_id);
  } else {
    w.batch.more_items()[w.batch_count - 1] = t.item;
    w.batch.more_env_ids()[w.batch_count - 1] = t.env_id;
  }
  sim::StepOutcome out;
  if (c.reset()) {
    reset_env(*s, &c);
    s->needs_reset = false;
  } else {
    out = s->env.step(c.action());
    steps_.fetch_add(1, std::memory_order_relaxed);
    if (s->env.done() && c.autoreset()) reset_env(*s, nullptr);
  }
  fill_observation(*s, obs);
  obs.reward(out.reward);
  obs.terminated(out.terminated);
  obs.truncated(out.truncated);
  obs.success(out.success);
  obs.reached_slot(out.reached_slot);
  return true;
}

// A reset adopts the newest version of the env's scenario (a running episode never changes).
// Returns the version the next reset will use.
std::shared_ptr<const sim::Scenario> Server::Impl::adopt_newest_scenario(EnvSession& s) {
  const uint64_t generation = scenario_commands_->generation();
  if (generation == s.scenario_generation) return s.drawn_scenario;  // nothing changed since
  s.scenario_generation = generation;
  std::shared_ptr<const sim::Scenario> newest;
  try {
    newest = store_->get(s.env.scenario().name);
  } catch (const sim::ScenarioNotFound&) {
    return s.drawn_scenario;  // deleted: the env keeps the version it has
  }
  if (newest == s.env.scenario_ptr()) return newest;
  try {
    s.env.set_scenario_at_reset(newest);
  } catch (const std::invalid_argument& e) {
    log_line(env_text(s.id) + " keeps scenario '" + newest->name + "' version " +
             std::to_string(s.env.scenario().version) + ": " + e.what());
    return s.drawn_scenario;
  }
  return newest;
}

void Server::Impl::reset_env(EnvSession& s, const wire::EnvCommand* c) {
  std::shared_ptr<const sim::Scenario> next = adopt_newest_scenario(s);
  std::unique_ptr<render::Renderer> renderer;
  if (next != s.drawn_scenario) {
    // A new version: a renderer for it, made before the switch so that a failure leaves the env
    // whole on its old version (its art is shared with every env that uses the same art).
    try {
      renderer = render::make_renderer(s.renderer->backend(), art_->assets(*next), next,
                                       s.renderer->width(), s.renderer->height());
    } catch (const std::exception& e) {
      log_line(env_text(s.id) + " keeps scenario '" + next->name + "' version " +
               std::to_string(s.drawn_scenario->version) + ": cannot draw version " +
               std::to_string(next->version) + ": " + e.what());
      s.env.set_scenario_at_reset(s.drawn_scenario);
    }
  }
  auto start = [&] {
    if (c && c->has_seed())
      s.env.reset(c->seed());
    else
      s.env.reset();
  };
  try {
    start();
  } catch (const std::exception& e) {
    if (!renderer) throw;  // the env's own version failed: the request's error
    // The new version validated but cannot lay out this episode (a Poisson region too tight for
    // its spacing): the env, left as it was, stays on the version it draws, as for art above.
    log_line(env_text(s.id) + " keeps scenario '" + next->name + "' version " +
             std::to_string(s.drawn_scenario->version) + ": cannot lay out version " +
             std::to_string(next->version) + ": " + e.what());
    renderer.reset();
    s.env.set_scenario_at_reset(s.drawn_scenario);
    start();
  }
  ++s.episodes;
  if (renderer) {
    s.renderer = std::move(renderer);
    s.drawn_scenario = std::move(next);
  }
}

void Server::Impl::do_create(Worker& w, Task& t) {
  wire::Reply& r = w.reply;
  const CreateJob& job = *t.create;
  const int slot = slots_.slot_of(t.env_id);
  auto fail = [&](wire::ErrorCode code, const std::string& msg) {
    sessions_[slot].reset();
    slots_.release(t.env_id);
    send_error(r, t.client_id, t.seq, 0, wire::REQUEST_CREATE_ENV, 0, code, msg, t.request_id);
  };
  std::shared_ptr<const render::Assets> assets;
  try {
    assets = art_->assets(*job.scenario);
  } catch (const std::exception& e) {
    return fail(wire::ERROR_SCENARIO_INVALID, "create env: scenario '" + job.scenario->name +
                                                  "' cannot be drawn: " + e.what());
  }
  std::unique_ptr<render::Renderer> renderer;
  try {
    renderer = render::make_renderer(job.backend, assets, job.scenario, job.width, job.height);
  } catch (const std::invalid_argument& e) {
    return fail(wire::ERROR_INVALID_ARGUMENT, std::string("create env: ") + e.what());
  } catch (const std::exception& e) {
    return fail(wire::ERROR_BACKEND_UNAVAILABLE, std::string("create env: render backend '") +
                                                     job.backend_name + "' unavailable: " + e.what());
  }
  try {  // the env lays out its first episode
    sessions_[slot] = std::make_unique<EnvSession>(t.env_id, t.client_id, job.scenario, job.config,
                                                   std::move(renderer));
    sessions_[slot]->scenario_generation = job.generation;
  } catch (const std::invalid_argument& e) {
    return fail(wire::ERROR_INVALID_ARGUMENT, std::string("create env: ") + e.what());
  } catch (const std::exception& e) {
    return fail(wire::ERROR_SCENARIO_INVALID, "create env: scenario '" + job.scenario->name + "' version " +
                                                  std::to_string(job.scenario->version) +
                                                  " cannot lay out an episode: " + e.what());
  }
  if (!clients_.attach_env(t.client_id, t.env_id))
    return fail(wire::ERROR_NOT_CONNECTED, not_connected_text(t.client_id));
  begin(r, t.client_id, t.seq, 0, wire::REQUEST_CREATE_ENV, t.env_id);
  clear_observation(r.obs());
  wire::EnvSpec& spec = r.spec();
  spec.width(static_cast<uint32_t>(job.width));
  spec.height(static_cast<uint32_t>(job.height));
  spec.num_actions(sim::kNumActions);
  spec.max_steps(static_cast<uint32_t>(job.scenario->max_steps));
  spec.scenario() = job.scenario->name;
  spec.difficulty() = job.difficulty;
  spec.split() = job.split;
  spec.render_backend() = job.backend_name;
  spec.scenario_version(static_cast<uint32_t>(job.scenario->version));
  send(r, t.request_id);
}

void Server::Impl::do_close(Worker& w, Task& t) {
  const bool silent = t.kind == Task::Kind::kReclaim;
  EnvSession* s = lookup(t.env_id);
  if (!s || s->owner != t.client_id) {
    if (silent) return;
    return send_error(w.reply, t.client_id, t.seq, t.item, wire::REQUEST_CLOSE_ENV, t.env_id,
                      s ? wire::ERROR_NOT_OWNER : wire::ERROR_UNKNOWN_ENV,
                      s ? env_text(t.env_id) + " belongs to another client"
                        : env_text(t.env_id) + " is not open on server '" + name_ + "'",
                      t.request_id);
  }
  sessions_[slots_.slot_of(t.env_id)].reset();
  slots_.release(t.env_id);
  if (silent) return;
  clients_.detach_env(t.client_id, t.env_id);
  begin(w.reply, t.client_id, t.seq, t.item, wire::REQUEST_CLOSE_ENV, t.env_id);
  clear_observation(w.reply.obs());
  send(w.reply, t.request_id);
}

}  // namespace langground::service
