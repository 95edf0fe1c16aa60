#include "server/service/server_impl.h"

namespace langground::service {

Server::Impl::Impl(const ServerOptions& o) : opt_(o), slots_(o.max_envs) {
  name_ = o.name.empty() ? default_peer_name("langground") : o.name;
  worker_count_ = o.workers > 0 ? o.workers : std::max(1u, std::thread::hardware_concurrency());
  store_ = std::make_unique<sim::ScenarioStore>(o.scenario_dir);
  for (const std::string& e : store_->load_errors()) log_line("scenario not loaded: " + e);
  art_ = std::make_unique<ScenarioArt>(o.wad_path.empty() ? render::default_wad_path() : o.wad_path);
  for (const sim::ScenarioSummary& info : store_->list()) {
    auto sc = store_->get(info.name);
    const std::vector<std::string> missing = art_->missing(*sc);
    if (!missing.empty())
      log_line("scenario '" + info.name + "' names art missing from the WAD (its envs cannot be "
               "created): " + missing.front() + (missing.size() > 1 ? " (and more)" : ""));
  }
  art_->assets(*store_->get(sim::ScenarioStore::kBuiltinName));  // fails early on a bad WAD
  if (!o.scenario_dir.empty())
    log_line("scenarios from '" + o.scenario_dir + "': " + std::to_string(store_->list().size()) +
             " (benchmark included)");
  scenario_commands_ = std::make_unique<ScenarioCommands>(
      *store_, *art_, EditPolicy{o.allow_edit, o.editor_token}, name_);
  sessions_.resize(o.max_envs);
  for (int i = 0; i < worker_count_; ++i) workers_.push_back(std::make_unique<Worker>());
  for (int i = 0; i < worker_count_; ++i)
    workers_[i]->thread = std::thread([this, i] { run_worker(i); });
  try {
    start_dds();
  } catch (...) {
    stop();
    throw;
  }
  admin_thread_ = std::thread([this] { run_admin(); });
  status_thread_ = std::thread([this] { run_status(); });
}

void Server::Impl::start_dds() {
  TransportOptions t = opt_.transport;
  t.participant_name = name_;
  participant_ = create_participant(t);
  register_wire_types(participant_);
  register_id_filter(participant_);
  request_topic_ = participant_->create_topic(wire::REQUEST_TOPIC, "langground::wire::Request",
                                              fdds::TOPIC_QOS_DEFAULT);
  reply_topic_ = participant_->create_topic(wire::REPLY_TOPIC, "langground::wire::Reply",
                                            fdds::TOPIC_QOS_DEFAULT);
  status_topic_ = participant_->create_topic(wire::STATUS_TOPIC, "langground::wire::ServerStatus",
                                             fdds::TOPIC_QOS_DEFAULT);
  if (!request_topic_ || !reply_topic_ || !status_topic_)
    throw std::runtime_error("cannot create the langground topics on domain " +
                             std::to_string(opt_.transport.domain));
  // Only requests addressed to this server; filtered at the writer where the peer supports it.
  request_filtered_ = participant_->create_contentfilteredtopic(
      "langground/request/" + std::to_string(id_), request_topic_, "server_id = %0",
      {std::to_string(id_)}, kIdFilterClass);
  auto* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!pub || !sub) throw std::runtime_error("cannot create a DDS publisher/subscriber");
  reply_writer_ = pub->create_datawriter(reply_topic_, command_writer_qos(256));
  status_writer_ = pub->create_datawriter(status_topic_, status_writer_qos());
  fdds::TopicDescription* req_desc = request_filtered_
                                         ? static_cast<fdds::TopicDescription*>(request_filtered_)
                                         : static_cast<fdds::TopicDescription*>(request_topic_);
  request_reader_ = sub->create_datareader(req_desc, command_reader_qos(64), this,
                                           fdds::StatusMask::data_available());
  if (!reply_writer_ || !status_writer_ || !request_reader_)
    throw std::runtime_error("cannot create the langground DDS endpoints");
}

void Server::Impl::stop() {
  {
    std::lock_guard<std::mutex> lock(status_mutex_);
    if (stopped_) return;
    stopped_ = stopping_ = true;
  }
  status_cv_.notify_all();
  if (request_reader_) request_reader_->set_listener(nullptr);
  { std::lock_guard<std::mutex> wait_for_dispatch(dispatch_mutex_); }
  if (status_thread_.joinable()) status_thread_.join();
  if (admin_thread_.joinable()) {
    admin_queue_.push(nullptr);
    admin_thread_.join();
  }
  for (auto& w : workers_) {
    Task t;
    t.kind = Task::Kind::kStop;
    w->queue.push(std::move(t));
  }
  for (auto& w : workers_)
    if (w->thread.joinable()) w->thread.join();
  delete_participant(participant_);
  participant_ = nullptr;
}

void Server::Impl::run_admin() {
  for (;;) {
    std::unique_ptr<AdminTask> task = admin_queue_.pop();
    if (!task) break;
    const wire::Request& req = task->request;
    wire::Reply& r = admin_reply_;
    begin(r, req.client_id(), req.seq(), 0, req.kind(), 0);
    clear_observation(r.obs());
    scenario_commands_->handle(req, r);
    if (r.error() == wire::ERROR_NONE && req.kind() != wire::REQUEST_SCENARIO_LIST &&
        req.kind() != wire::REQUEST_SCENARIO_GET && !opt_.quiet)
      log_line("client " + std::to_string(req.client_id()) + ": scenario '" +
               (r.scenarios().empty() ? req.scenario().name() : r.scenarios()[0].name()) + "' " +
               (req.kind() == wire::REQUEST_SCENARIO_DELETE
                    ? std::string("deleted")
                    : "now at version " + std::to_string(r.scenarios()[0].version())));
    send(r, task->request_id);
    --admin_backlog_;
  }
}

// ---- status and leases ----

void Server::Impl::publish_status(double steps_per_second) {
  wire::ServerStatus st;
  st.server_id(id_);
  st.name(name_);
  st.protocol_version(wire::PROTOCOL_VERSION);
  st.envs_open(static_cast<uint32_t>(slots_.open()));
  st.capacity(static_cast<uint32_t>(slots_.capacity()));
  st.clients(static_cast<uint32_t>(clients_.size()));
  st.workers(static_cast<uint32_t>(worker_count_));
  st.steps_served(steps_.load());
  st.steps_per_second(steps_per_second);
  st.lease_ms(static_cast<uint32_t>(opt_.lease_ms));
  st.period_ms(static_cast<uint32_t>(opt_.status_ms));
  status_writer_->write(&st);
}

void Server::Impl::run_status() {
  using Clock = std::chrono::steady_clock;
  const auto tick = std::chrono::milliseconds(std::max(10, std::min(opt_.status_ms, opt_.lease_ms / 4)));
  const auto period = std::chrono::milliseconds(opt_.status_ms);
  auto last_publish = Clock::now();
  uint64_t last_steps = 0;
  publish_status(0);
  auto last_wake = Clock::now();
  std::unique_lock<std::mutex> lock(status_mutex_);
  while (!stopping_) {
    status_cv_.wait_for(lock, tick, [&] { return stopping_; });
    if (stopping_) break;
    lock.unlock();
    // This loop wakes every tick; a much longer gap means the process was stopped (an embedded
    // server is stopped with its trainer), and the pause must not count as its clients' silence.
    const auto woke = Clock::now();
    const auto stalled = woke - last_wake - tick;
    if (stalled > std::chrono::milliseconds(opt_.lease_ms / 4)) {
      clients_.forgive(stalled);
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(stalled).count();
      if (!opt_.quiet) log_line("resumed after a " + std::to_string(ms) + " ms pause; client leases extended by it");
    }
    last_wake = woke;
    for (auto& gone : clients_.expire(std::chrono::milliseconds(opt_.lease_ms)))
      reclaim(std::move(gone), "lease expired");
    const auto now = Clock::now();
    if (now - last_publish >= period) {
      const uint64_t steps = steps_.load();
      const double secs = std::chrono::duration<double>(now - last_publish).count();
      publish_status(static_cast<double>(steps - last_steps) / secs);
      last_steps = steps;
      last_publish = now;
    }
    lock.lock();
  }
}

// ---- public face ----

Server::Server(const ServerOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Server::~Server() { stop(); }
void Server::stop() {
  if (impl_) impl_->stop();
}
uint64_t Server::id() const { return impl_->id_; }
const std::string& Server::name() const { return impl_->name_; }
int Server::workers() const { return impl_->worker_count_; }
ServerCounters Server::counters() const {
  ServerCounters c;
  c.envs_open = impl_->slots_.open();
  c.capacity = impl_->slots_.capacity();
  c.clients = impl_->clients_.size();
  c.steps_served = impl_->steps_.load();
  return c;
}

}  // namespace langground::service
