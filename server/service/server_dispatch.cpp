// Requests, on the DDS receive thread: checked, answered at once or queued for a worker.
#include "server/service/server_impl.h"

namespace langground::service {

void Server::Impl::on_data_available(fdds::DataReader* reader) {
  std::lock_guard<std::mutex> lock(dispatch_mutex_);
  fdds::SampleInfo info;
  while (reader->take_next_sample(&request_, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    if (request_.server_id() != id_) continue;  // filter fallback
    try {
      handle_request(request_, info.sample_identity);
    } catch (const std::exception& e) {
      log_line(std::string("internal error while handling a request: ") + e.what());
    }
  }
}

void Server::Impl::begin(wire::Reply& r, uint64_t client, uint64_t seq, uint32_t item,
                         wire::RequestKind kind, uint64_t env_id) {
  r.client_id(client);
  r.server_id(id_);
  r.seq(seq);
  r.item(item);
  r.kind(kind);
  r.error(wire::ERROR_NONE);
  r.message().clear();
  r.protocol_version(wire::PROTOCOL_VERSION);
  r.env_id(env_id);
  clear_spec(r.spec());
  r.server_name().clear();  // a handshake's, on the buffer it shares with error replies
  r.lease_ms(0);
}

void Server::Impl::send(wire::Reply& r, const SampleIdentity& rid) {
  WriteParams wp;  // a fresh one per write: write() overwrites it
  wp.related_sample_identity(rid);
  if (!reply_writer_->write(&r, wp))
    log_line("could not write a reply to client " + std::to_string(r.client_id()));
}

void Server::Impl::send_error(wire::Reply& r, uint64_t client, uint64_t seq, uint32_t item,
                              wire::RequestKind kind, uint64_t env_id, wire::ErrorCode code,
                              const std::string& message, const SampleIdentity& rid) {
  begin(r, client, seq, item, kind, env_id);
  clear_observation(r.obs());
  r.error(code);
  r.message() = message;
  send(r, rid);
}

std::string Server::Impl::not_connected_text(uint64_t client) const {
  return "client " + std::to_string(client) + " is not connected to server '" + name_ +
         "' (no handshake yet, or its lease of " + std::to_string(opt_.lease_ms) +
         " ms expired and its envs were closed)";
}

void Server::Impl::handle_request(const wire::Request& req, const SampleIdentity& rid) {
  const uint64_t client = req.client_id();
  wire::Reply& r = dispatch_reply_;
  if (req.protocol_version() != wire::PROTOCOL_VERSION) {
    send_error(r, client, req.seq(), wire::ITEM_WHOLE_REQUEST, req.kind(), 0,
               wire::ERROR_VERSION_MISMATCH,
               "protocol version mismatch: the client speaks protocol version " +
                   std::to_string(req.protocol_version()) + ", server '" + name_ +
                   "' speaks protocol version " + std::to_string(wire::PROTOCOL_VERSION) +
                   "; use a client and server built from the same langground release",
               rid);
    return;
  }
  switch (req.kind()) {
    case wire::REQUEST_HANDSHAKE:
      handle_handshake(req, rid);
      return;
    case wire::REQUEST_HEARTBEAT:
      if (!clients_.touch(client))
        send_error(r, client, req.seq(), wire::ITEM_WHOLE_REQUEST, req.kind(), 0,
                   wire::ERROR_NOT_CONNECTED, not_connected_text(client), rid);
      return;
    case wire::REQUEST_DISCONNECT:
      reclaim(clients_.remove(client), "disconnected");
      return;
    case wire::REQUEST_CREATE_ENV:
      handle_create(req, rid);
      return;
    case wire::REQUEST_STEP:
      dispatch_env_commands(req, rid, Task::Kind::kStep);
      return;
    case wire::REQUEST_CLOSE_ENV:
      dispatch_env_commands(req, rid, Task::Kind::kClose);
      return;
    default:
      break;
  }
  if (is_scenario_request(req.kind())) {
    if (!clients_.touch(client))
      return send_error(r, client, req.seq(), 0, req.kind(), 0, wire::ERROR_NOT_CONNECTED,
                        not_connected_text(client), rid);
    if (admin_backlog_.load() >= kMaxAdminBacklog)
      return send_error(r, client, req.seq(), 0, req.kind(), 0, wire::ERROR_CAPACITY,
                        "server '" + name_ + "' has " + std::to_string(kMaxAdminBacklog) +
                            " scenario commands queued already; retry later",
                        rid);
    ++admin_backlog_;
    auto task = std::make_unique<AdminTask>();
    task->request = req;
    task->request_id = rid;
    admin_queue_.push(std::move(task));
    return;
  }
  send_error(r, client, req.seq(), wire::ITEM_WHOLE_REQUEST, req.kind(), 0,
             wire::ERROR_UNKNOWN_REQUEST,
             "request kind " + std::to_string(static_cast<uint32_t>(req.kind())) +
                 " is not implemented by server '" + name_ + "' (protocol version " +
                 std::to_string(wire::PROTOCOL_VERSION) + ")",
             rid);
}

void Server::Impl::handle_handshake(const wire::Request& req, const SampleIdentity& rid) {
  wire::Reply& r = dispatch_reply_;
  const bool fresh = clients_.add(req.client_id(), req.client_name());
  if (fresh && !opt_.quiet)
    log_line("client " + std::to_string(req.client_id()) + " ('" + req.client_name() +
             "') connected");
  begin(r, req.client_id(), req.seq(), 0, req.kind(), 0);
  clear_observation(r.obs());
  r.server_name() = name_;
  r.lease_ms(static_cast<uint32_t>(opt_.lease_ms));
  send(r, rid);
}

void Server::Impl::handle_create(const wire::Request& req, const SampleIdentity& rid) {
  wire::Reply& r = dispatch_reply_;
  const uint64_t client = req.client_id();
  auto fail = [&](wire::ErrorCode code, const std::string& msg) {
    send_error(r, client, req.seq(), 0, req.kind(), 0, code, msg, rid);
  };
  if (!clients_.touch(client)) return fail(wire::ERROR_NOT_CONNECTED, not_connected_text(client));
  const wire::CreateEnvArgs& a = req.create();
  auto job = std::make_unique<CreateJob>();
  job->generation = scenario_commands_->generation();
  try {
    job->scenario = store_->get(a.scenario().empty() ? sim::ScenarioStore::kBuiltinName : a.scenario());
  } catch (const sim::ScenarioNotFound&) {
    std::string names;
    for (const sim::ScenarioSummary& info : store_->list())
      names += (names.empty() ? "'" : ", '") + info.name + "'";
    return fail(wire::ERROR_INVALID_ARGUMENT, "create env: unknown scenario '" + a.scenario() +
                                                  "' (server '" + name_ + "' hosts: " + names + ")");
  }
  try {
    job->config.difficulty = sim::parse_difficulty(a.difficulty().empty() ? "easy" : a.difficulty());
    job->config.split = sim::parse_split(a.split().empty() ? "train" : a.split());
    job->backend =
        render::parse_backend(a.render_backend().empty() ? "software" : a.render_backend());
  } catch (const std::exception& e) {
    return fail(wire::ERROR_INVALID_ARGUMENT, std::string("create env: ") + e.what());
  }
  const long w = a.width(), h = a.height();
  if (w < render::kMinSize || w > render::kMaxSize || h < render::kMinSize || h > render::kMaxSize)
    return fail(wire::ERROR_INVALID_ARGUMENT,
                "create env: frame size " + std::to_string(w) + "x" + std::to_string(h) +
                    " is outside [" + std::to_string(render::kMinSize) + ", " +
                    std::to_string(render::kMaxSize) + "] per side");
  if (w * h > opt_.max_pixels)
    return fail(wire::ERROR_INVALID_ARGUMENT,
                "create env: frame size " + std::to_string(w) + "x" + std::to_string(h) + " = " +
                    std::to_string(w * h) + " pixels exceeds this server's limit of " +
                    std::to_string(opt_.max_pixels));
  if (a.has_living_reward() && !std::isfinite(a.living_reward()))
    return fail(wire::ERROR_INVALID_ARGUMENT,
                "create env: living reward " + std::to_string(a.living_reward()) + " is not finite");
  job->config.seed = a.seed();
  if (a.has_living_reward()) job->config.living_reward = a.living_reward();
  job->width = static_cast<int>(w);
  job->height = static_cast<int>(h);
  job->difficulty = sim::to_string(job->config.difficulty);
  job->split = sim::to_string(job->config.split);
  job->backend_name = render::to_string(job->backend);
  const uint64_t env_id = slots_.allocate();
  if (env_id == 0)
    return fail(wire::ERROR_CAPACITY, "server '" + name_ + "' already hosts its maximum of " +
                                          std::to_string(slots_.capacity()) + " envs");
  Task t;
  t.kind = Task::Kind::kCreate;
  t.client_id = client;
  t.seq = req.seq();
  t.env_id = env_id;
  t.request_id = rid;
  t.create = std::move(job);
  workers_[slots_.slot_of(env_id) % worker_count_]->queue.push(std::move(t));
}

void Server::Impl::dispatch_env_commands(const wire::Request& req, const SampleIdentity& rid,
                                         Task::Kind kind) {
  wire::Reply& r = dispatch_reply_;
  const uint64_t client = req.client_id();
  const auto& envs = req.envs();
  auto fail_all = [&](wire::ErrorCode code, const std::string& msg) {
    send_error(r, client, req.seq(), wire::ITEM_WHOLE_REQUEST, req.kind(), 0, code, msg, rid);
  };
  if (!clients_.touch(client)) return fail_all(wire::ERROR_NOT_CONNECTED, not_connected_text(client));
  if (envs.empty())
    return fail_all(wire::ERROR_INVALID_ARGUMENT, "the request names no env (envs is empty)");
  if (envs.size() > static_cast<size_t>(opt_.max_batch))
    return fail_all(wire::ERROR_INVALID_ARGUMENT,
                    "the request names " + std::to_string(envs.size()) +
                        " envs; server '" + name_ + "' takes at most " +
                        std::to_string(opt_.max_batch) + " per request");
  // Per worker: which of this request's commands come first and last (results are batched).
  first_of_worker_.assign(worker_count_, -1);
  last_of_worker_.assign(worker_count_, -1);
  for (size_t i = 0; i < envs.size(); ++i) {
    const int slot = slots_.slot_of(envs[i].env_id());
    if (slot < 0) continue;
    const int wk = slot % worker_count_;
    if (first_of_worker_[wk] < 0) first_of_worker_[wk] = static_cast<int>(i);
    last_of_worker_[wk] = static_cast<int>(i);
  }
  for (size_t i = 0; i < envs.size(); ++i) {
    const uint64_t env_id = envs[i].env_id();
    const int slot = slots_.slot_of(env_id);
    if (slot < 0) {
      send_error(r, client, req.seq(), static_cast<uint32_t>(i), req.kind(), env_id,
                 wire::ERROR_UNKNOWN_ENV,
                 env_text(env_id) + " is not an env id of server '" + name_ + "'", rid);
      continue;
    }
    Task t;
    t.kind = kind;
    t.client_id = client;
    t.seq = req.seq();
    t.env_id = env_id;
    t.item = static_cast<uint32_t>(i);
    t.batch_first = first_of_worker_[slot % worker_count_] == static_cast<int>(i);
    t.batch_last = last_of_worker_[slot % worker_count_] == static_cast<int>(i);
    t.cmd = envs[i];
    t.request_id = rid;
    if (kind == Task::Kind::kStep && envs.size() == 1 && try_step_inline(slot % worker_count_, t))
      continue;
    workers_[slot % worker_count_]->queue.push(std::move(t));
  }
}

void Server::Impl::reclaim(ClientRegistry::Removed&& gone, const char* why) {
  if (gone.name.empty() && gone.envs.empty()) return;
  if (!opt_.quiet || std::string(why) != "disconnected")
    log_line("client " + std::to_string(gone.client_id) + " ('" + gone.name + "') " + why +
             " after " + std::to_string(gone.silent_ms) + " ms of silence; closing its " +
             std::to_string(gone.envs.size()) + " env(s)");
  for (uint64_t env_id : gone.envs) {
    Task t;
    t.kind = Task::Kind::kReclaim;
    t.client_id = gone.client_id;
    t.env_id = env_id;
    workers_[slots_.slot_of(env_id) % worker_count_]->queue.push(std::move(t));
  }
}

}  // namespace langground::service
