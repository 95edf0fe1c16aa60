#include "server/service/server.h"

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastrtps/rtps/common/WriteParams.h>

#include "idl/langground.h"
#include "server/render/assets.h"
#include "server/render/renderer.h"
#include "server/service/client_registry.h"
#include "server/service/dds_participant.h"
#include "server/service/env_session.h"
#include "server/service/id_filter.h"
#include "server/service/identity.h"
#include "server/service/log.h"
#include "server/service/scenario_art.h"
#include "server/service/scenario_commands.h"
#include "server/service/task_queue.h"
#include "server/service/wire_types.h"
#include "server/sim/kinematics.h"
#include "server/sim/scenario.h"
#include "server/sim/scenario_store.h"

namespace langground::service {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SampleIdentity;
using eprosima::fastrtps::rtps::WriteParams;

namespace {

struct CreateJob {
  std::shared_ptr<const sim::Scenario> scenario;  // the newest version when the request came
  uint64_t generation = 0;                        // of the scenario commands, read before it
  sim::EnvConfig config;
  render::Backend backend = render::Backend::kSoftware;
  int width = 0, height = 0;
  std::string difficulty, split, backend_name;
};

struct Task {
  enum class Kind : uint8_t { kNone, kStep, kCreate, kClose, kReclaim, kStop };
  Kind kind = Kind::kNone;
  uint64_t client_id = 0, seq = 0, env_id = 0;
  uint32_t item = 0;
  bool batch_first = false;  // kStep: first / last command of its request on this worker
  bool batch_last = false;
  wire::EnvCommand cmd;
  SampleIdentity request_id;
  std::unique_ptr<CreateJob> create;
};

void clear_observation(wire::Observation& obs) {
  obs.width(0);
  obs.height(0);
  obs.rgb().clear();  // keeps capacity
  obs.instruction().clear();
  obs.step(0);
  obs.episode(0);
  obs.reward(0);
  obs.terminated(false);
  obs.truncated(false);
  obs.success(false);
  obs.reached_slot(-1);
  obs.truth().objects().clear();
}

std::string env_text(uint64_t env_id) { return "env " + std::to_string(env_id); }

bool is_scenario_request(wire::RequestKind k) {
  return k >= wire::REQUEST_SCENARIO_LIST && k <= wire::REQUEST_SCENARIO_DELETE;
}

constexpr int kMaxAdminBacklog = 64;

// A scenario command waiting for the admin thread (null: stop).
struct AdminTask {
  wire::Request request;
  SampleIdentity request_id;
};

}  // namespace

class Server::Impl : public fdds::DataReaderListener {
 public:
  explicit Impl(const ServerOptions& o);
  ~Impl() override { stop(); }
  void stop();

  void on_data_available(fdds::DataReader* reader) override;

  ServerOptions opt_;
  uint64_t id_ = random_peer_id();
  std::string name_;
  int worker_count_ = 1;
  std::unique_ptr<sim::ScenarioStore> store_;
  std::unique_ptr<ScenarioArt> art_;
  std::unique_ptr<ScenarioCommands> scenario_commands_;
  ClientRegistry clients_;
  SlotTable slots_;
  std::vector<std::unique_ptr<EnvSession>> sessions_;  // by slot; slot s belongs to worker s % W
  std::atomic<uint64_t> steps_{0};

 private:
  struct Worker {
    TaskQueue<Task> queue;
    std::mutex exec;  // held while a task runs: by the worker thread, or by the dispatcher inline
    std::thread thread;
    wire::Reply reply;  // reused for every reply this worker sends
    wire::Reply batch;  // step results of one request, sent as one sample
    size_t batch_count = 0;
    size_t batch_bytes = 0;
  };

  void start_dds();
  void handle_request(const wire::Request& req, const SampleIdentity& rid);
  void handle_handshake(const wire::Request& req, const SampleIdentity& rid);
  void handle_create(const wire::Request& req, const SampleIdentity& rid);
  void dispatch_env_commands(const wire::Request& req, const SampleIdentity& rid, Task::Kind kind);
  void reclaim(ClientRegistry::Removed&& gone, const char* why);
  void run_admin();
  std::shared_ptr<const sim::Scenario> adopt_newest_scenario(EnvSession& s);
  void reset_env(EnvSession& s, const wire::EnvCommand* c);

  void run_worker(int index);
  void run_task(Worker& w, Task& t, int index);
  bool try_step_inline(int worker, Task& t);
  void do_step(Worker& w, Task& t);
  bool step_into(Worker& w, Task& t, wire::Observation& obs);
  wire::Observation& next_batch_slot(Worker& w, const Task& t);
  void flush_batch(Worker& w, const Task& t);
  void do_create(Worker& w, Task& t);
  void do_close(Worker& w, Task& t);
  EnvSession* lookup(uint64_t env_id);
  void run_status();
  void publish_status(double steps_per_second);

  // Reply helpers: begin() fills the header and clears the payload; send() correlates and writes.
  void begin(wire::Reply& r, uint64_t client, uint64_t seq, uint32_t item, wire::RequestKind kind,
             uint64_t env_id);
  void send(wire::Reply& r, const SampleIdentity& rid);
  void send_error(wire::Reply& r, uint64_t client, uint64_t seq, uint32_t item,
                  wire::RequestKind kind, uint64_t env_id, wire::ErrorCode code,
                  const std::string& message, const SampleIdentity& rid);
  std::string not_connected_text(uint64_t client) const;

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Topic* request_topic_ = nullptr;
  fdds::Topic* reply_topic_ = nullptr;
  fdds::Topic* status_topic_ = nullptr;
  fdds::ContentFilteredTopic* request_filtered_ = nullptr;
  fdds::DataWriter* reply_writer_ = nullptr;
  fdds::DataWriter* status_writer_ = nullptr;
  fdds::DataReader* request_reader_ = nullptr;

  std::vector<std::unique_ptr<Worker>> workers_;
  std::mutex dispatch_mutex_;  // the DDS listener may be called from several receive threads
  wire::Request request_;      // the dispatcher's reused sample
  wire::Reply dispatch_reply_;
  std::vector<int> first_of_worker_, last_of_worker_;  // dispatcher scratch, reused
  std::mutex status_mutex_;
  std::condition_variable status_cv_;
  bool stopping_ = false;
  bool stopped_ = false;
  std::thread status_thread_;
  // Scenario commands run here, one at a time, so that checking art in the WAD never holds up
  // the dispatch of env commands.
  TaskQueue<std::unique_ptr<AdminTask>> admin_queue_{16};
  std::atomic<int> admin_backlog_{0};  // queued scenario commands, bounded against floods
  std::thread admin_thread_;
  wire::Reply admin_reply_;
};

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

// ---- dispatch (DDS receive thread) ----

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

// ---- workers ----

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
  if (c && c->has_seed())
    s.env.reset(c->seed());
  else
    s.env.reset();
  ++s.episodes;
  if (renderer) {
    s.renderer = std::move(renderer);
    s.drawn_scenario = std::move(next);
  }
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
  try {
    auto renderer = render::make_renderer(job.backend, assets, job.scenario, job.width, job.height);
    sessions_[slot] = std::make_unique<EnvSession>(t.env_id, t.client_id, job.scenario, job.config,
                                                   std::move(renderer));
    sessions_[slot]->scenario_generation = job.generation;
  } catch (const std::invalid_argument& e) {
    return fail(wire::ERROR_INVALID_ARGUMENT, std::string("create env: ") + e.what());
  } catch (const std::exception& e) {
    return fail(wire::ERROR_BACKEND_UNAVAILABLE, std::string("create env: render backend '") +
                                                     job.backend_name + "' unavailable: " + e.what());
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
