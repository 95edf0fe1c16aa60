#include "client_sdk/src/client_core.h"

#include <algorithm>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "client_sdk/src/running_time_wait.h"
#include "server/service/dds_participant.h"
#include "server/service/id_filter.h"
#include "server/service/identity.h"
#include "server/service/wire_types.h"

namespace langground::detail {

namespace fdds = eprosima::fastdds::dds;
static_assert(kProtocolVersion == wire::PROTOCOL_VERSION, "SDK and IDL protocol versions differ");

namespace {

ServerInfo to_info(const wire::ServerStatus& s) {
  ServerInfo i;
  i.id = s.server_id();
  i.name = s.name();
  i.protocol_version = s.protocol_version();
  i.envs_open = s.envs_open();
  i.capacity = s.capacity();
  i.clients = s.clients();
  i.workers = s.workers();
  i.steps_served = s.steps_served();
  i.steps_per_second = s.steps_per_second();
  i.lease_ms = s.lease_ms();
  return i;
}

}  // namespace

ErrorCode from_wire(wire::ErrorCode c) {
  switch (c) {
    case wire::ERROR_NONE: return ErrorCode::kNone;
    case wire::ERROR_VERSION_MISMATCH: return ErrorCode::kVersionMismatch;
    case wire::ERROR_NOT_CONNECTED: return ErrorCode::kNotConnected;
    case wire::ERROR_UNKNOWN_ENV: return ErrorCode::kUnknownEnv;
    case wire::ERROR_NOT_OWNER: return ErrorCode::kNotOwner;
    case wire::ERROR_INVALID_ACTION: return ErrorCode::kInvalidAction;
    case wire::ERROR_INVALID_ARGUMENT: return ErrorCode::kInvalidArgument;
    case wire::ERROR_EPISODE_OVER: return ErrorCode::kEpisodeOver;
    case wire::ERROR_NOT_RESET: return ErrorCode::kNotReset;
    case wire::ERROR_CAPACITY: return ErrorCode::kCapacity;
    case wire::ERROR_BACKEND_UNAVAILABLE: return ErrorCode::kBackendUnavailable;
    case wire::ERROR_UNKNOWN_REQUEST: return ErrorCode::kUnknownRequest;
    case wire::ERROR_INTERNAL: return ErrorCode::kInternal;
    case wire::ERROR_SCENARIO_NOT_FOUND: return ErrorCode::kScenarioNotFound;
    case wire::ERROR_SCENARIO_EXISTS: return ErrorCode::kScenarioExists;
    case wire::ERROR_SCENARIO_READ_ONLY: return ErrorCode::kScenarioReadOnly;
    case wire::ERROR_SCENARIO_INVALID: return ErrorCode::kScenarioInvalid;
    case wire::ERROR_PERMISSION_DENIED: return ErrorCode::kPermissionDenied;
  }
  return ErrorCode::kInternal;
}

void take_observation(wire::Observation& o, StepResult& out) {
  Observation& ob = out.observation;
  ob.rgb.swap(o.rgb());  // no copy; the sample keeps the old buffer for the next reply
  ob.width = static_cast<int>(o.width());
  ob.height = static_cast<int>(o.height());
  ob.instruction = o.instruction();
  ob.step = o.step();
  out.reward = o.reward();
  out.terminated = o.terminated();
  out.truncated = o.truncated();
  out.info.success = o.success();
  out.info.reached_slot = o.reached_slot();
  out.info.episode = o.episode();
  out.info.scenario_version = o.scenario_version();
  out.info.max_steps = static_cast<int>(o.max_steps());
  const wire::GroundTruth& t = o.truth();
  GroundTruth& g = out.info.truth;
  g.agent_x = t.agent().x();
  g.agent_y = t.agent().y();
  g.agent_angle_deg = t.agent().angle_deg();
  g.objects.resize(t.objects().size());
  for (size_t k = 0; k < t.objects().size(); ++k) {
    const wire::ObjectTruth& s = t.objects()[k];
    g.objects[k].class_index = s.class_index();
    g.objects[k].class_name = s.class_name();
    g.objects[k].x = s.x();
    g.objects[k].y = s.y();
  }
  g.correct_slot = t.correct_slot();
  g.correct_class = t.correct_class();
  g.instruction_index = t.instruction_index();
}

ClientCore::ClientCore(const ClientOptions& options) : options_(options), id_(service::random_peer_id()) {
  if (options_.name.empty()) options_.name = service::default_peer_name("client");
  if (options_.embedded_server) {
    EmbeddedServerOptions eo;
    eo.domain = options_.domain;
    eo.workers = options_.embedded_workers;
    eo.scenario_dir = options_.embedded_scenario_dir;
    eo.profile_file = options_.profile_file;
    eo.profile_name = options_.profile_name;
    embedded_ = std::make_unique<EmbeddedServer>(eo);
  }
  service::TransportOptions t;
  t.domain = options_.domain;
  t.profile_file = options_.profile_file;
  t.profile_name = options_.profile_name;
  t.participant_name = options_.name;
  t.shm_segment_bytes = 2u << 20;  // a client sends only small requests
  try {
    participant_ = service::create_participant(t);
  } catch (const std::exception& e) {
    throw Error(std::string("langground client: ") + e.what());
  }
  service::register_wire_types(participant_);
  service::register_id_filter(participant_);
  auto* req_topic = participant_->create_topic(wire::REQUEST_TOPIC, "langground::wire::Request",
                                               fdds::TOPIC_QOS_DEFAULT);
  auto* rep_topic = participant_->create_topic(wire::REPLY_TOPIC, "langground::wire::Reply",
                                               fdds::TOPIC_QOS_DEFAULT);
  auto* st_topic = participant_->create_topic(wire::STATUS_TOPIC, "langground::wire::ServerStatus",
                                              fdds::TOPIC_QOS_DEFAULT);
  auto* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!req_topic || !rep_topic || !st_topic || !pub || !sub) {
    service::delete_participant(participant_);
    throw Error("langground client: cannot create the DDS topics on domain " +
                std::to_string(options_.domain));
  }
  // Replies for this client only (filtered at the server's writer where supported).
  auto* mine = participant_->create_contentfilteredtopic(
      "langground/reply/" + std::to_string(id_), rep_topic, "client_id = %0", {std::to_string(id_)},
      service::kIdFilterClass);
  fdds::TopicDescription* rep_desc = mine ? static_cast<fdds::TopicDescription*>(mine)
                                          : static_cast<fdds::TopicDescription*>(rep_topic);
  request_writer_ = pub->create_datawriter(req_topic, service::command_writer_qos(64));
  reply_reader_ = sub->create_datareader(rep_desc, service::command_reader_qos(256), this,
                                         fdds::StatusMask::data_available());
  status_reader_ = sub->create_datareader(st_topic, service::status_reader_qos(), this,
                                          fdds::StatusMask::data_available());
  if (!request_writer_ || !reply_reader_ || !status_reader_) {
    service::delete_participant(participant_);
    throw Error("langground client: cannot create the DDS endpoints on domain " +
                std::to_string(options_.domain));
  }
  heartbeat_thread_ = std::thread([this] { heartbeat_loop(); });
}

ClientCore::~ClientCore() {
  {
    std::lock_guard<std::mutex> lock(heartbeat_mutex_);
    stopping_ = true;
  }
  heartbeat_cv_.notify_all();
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
  // Tell every server we leave so our envs are freed now rather than at lease expiry.
  std::vector<uint64_t> servers;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, s] : sessions_) servers.push_back(id);
  }
  for (uint64_t s : servers) {
    wire::Request bye;
    bye.kind(wire::REQUEST_DISCONNECT);
    send_oneway(bye, s);
  }
  if (!servers.empty() && request_writer_)
    request_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 500000000u));
  if (reply_reader_) reply_reader_->set_listener(nullptr);
  if (status_reader_) status_reader_->set_listener(nullptr);
  { std::lock_guard<std::mutex> wait_for_listener(listener_mutex_); }
  service::delete_participant(participant_);
  embedded_.reset();
}

void ClientCore::on_data_available(fdds::DataReader* reader) {
  std::lock_guard<std::mutex> lock(listener_mutex_);
  fdds::SampleInfo info;
  if (reader == reply_reader_) {
    while (reader->take_next_sample(&reply_sample_, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data && reply_sample_.client_id() == id_) on_reply(reply_sample_);
  } else if (reader == status_reader_) {
    while (reader->take_next_sample(&status_sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> g(mutex_);
      KnownServer& k = statuses_[status_sample_.server_id()];
      k.info = to_info(status_sample_);
      k.seen = std::chrono::steady_clock::now();
      k.period_ms = std::max<uint32_t>(1, status_sample_.period_ms());
      status_cv_.notify_all();
    }
  }
}

void ClientCore::on_reply(const wire::Reply& cr) {
  wire::Reply& r = const_cast<wire::Reply&>(cr);  // our own sample: its frame buffer is swapped out
  std::unique_lock<std::mutex> lock(mutex_);
  Call* call = nullptr;
  for (Call* c : calls_)
    if (c->seq == r.seq() && c->server_id == r.server_id()) call = c;
  if (!call && r.kind() == wire::REQUEST_HEARTBEAT && r.error() == wire::ERROR_NOT_CONNECTED)
    forget_session(r.server_id(), r.seq());  // the lease expired while this client was idle or stopped
  if (!call || call->done) {  // late reply of a call that timed out, or a heartbeat error
    // An env created after its caller gave up waiting would hold a slot of the server for as
    // long as this client lives: close it.
    if (!call && r.kind() == wire::REQUEST_CREATE_ENV && r.error() == wire::ERROR_NONE && r.env_id() != 0) {
      lock.unlock();
      wire::Request close;
      close.kind(wire::REQUEST_CLOSE_ENV);
      close.envs().resize(1);
      close.envs()[0].env_id(r.env_id());
      send_oneway(close, r.server_id());
    }
    return;
  }
  if (r.item() == wire::ITEM_WHOLE_REQUEST) {
    call->error = from_wire(r.error());
    call->message = r.message();
    call->error_item = wire::ITEM_WHOLE_REQUEST;
    call->done = true;
    call->cv.notify_all();
    return;
  }
  if (r.error() != wire::ERROR_NONE) {
    if (call->error == ErrorCode::kNone) {
      call->error = from_wire(r.error());
      call->message = r.message();
      call->error_item = r.item();
    }
  } else if (call->control) {
    *call->control = r;
  } else if (call->results) {
    // The main observation, then the ones batched with it.
    auto take = [&](uint32_t item, wire::Observation& o) {
      if (item >= call->expected) return;
      const uint32_t index = call->index_map ? call->index_map[item] : item;
      take_observation(o, call->results[index]);
    };
    take(r.item(), r.obs());
    const size_t more = std::min(r.more_items().size(), r.more_obs().size());
    for (size_t k = 0; k < more; ++k) take(r.more_items()[k], r.more_obs()[k]);
    call->received += more;
  }
  if (++call->received >= call->expected) {
    call->done = true;
    call->cv.notify_all();
  }
}

std::vector<ServerInfo> ClientCore::servers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ServerInfo> out;
  const auto now = std::chrono::steady_clock::now();
  for (const auto& [id, k] : statuses_) {
    // A server is gone when three status periods (at least 3 s) pass without news.
    const auto stale = std::chrono::milliseconds(std::max<uint32_t>(3000, 3 * k.period_ms));
    if (now - k.seen <= stale) out.push_back(k.info);
  }
  return out;
}

std::vector<ServerInfo> ClientCore::wait_for_servers(size_t count, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    auto list = servers();
    if (list.size() >= count) return list;
    std::unique_lock<std::mutex> lock(mutex_);
    if (status_cv_.wait_until(lock, deadline) == std::cv_status::timeout &&
        std::chrono::steady_clock::now() >= deadline) {
      lock.unlock();
      list = servers();
      if (list.size() >= count) return list;
      throw TimeoutError("timed out after " + std::to_string(timeout.count()) +
                         " ms waiting for " + std::to_string(count) +
                         " langground server(s) on DDS domain " + std::to_string(options_.domain) +
                         ": " + std::to_string(list.size()) +
                         " found (is langground-server running with --domain " +
                         std::to_string(options_.domain) + "?)");
    }
  }
}

std::string ClientCore::server_text(uint64_t server_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string name;
  if (auto it = sessions_.find(server_id); it != sessions_.end()) name = it->second.name;
  else if (auto st = statuses_.find(server_id); st != statuses_.end()) name = st->second.info.name;
  return "server '" + name + "' (id " + std::to_string(server_id) + ") on DDS domain " +
         std::to_string(options_.domain);
}

namespace {

long free_capacity(const ServerInfo& s) { return static_cast<long>(s.capacity) - s.envs_open; }

}  // namespace

uint64_t ClientCore::choose_server(uint64_t server_id) {
  if (server_id == 0 && embedded_) server_id = embedded_->id();  // the natural target when none is named
  if (server_id == 0) {
    auto list = wait_for_servers(1, options_.connect_timeout);
    // A server of another protocol version only when there is no other (its handshake then says why).
    auto rank = [&](const ServerInfo& s) { return std::make_pair(s.protocol_version == options_.protocol_version, free_capacity(s)); };
    auto best = std::max_element(list.begin(), list.end(), [&](const ServerInfo& a, const ServerInfo& b) {
      return rank(a) != rank(b) ? rank(a) < rank(b) : a.id > b.id;
    });
    server_id = best->id;
  }
  handshake(server_id);
  return server_id;
}

std::vector<ServerInfo> ClientCore::servers_for_spread() {
  std::vector<ServerInfo> all = wait_for_servers(1, options_.connect_timeout), usable;
  for (const ServerInfo& s : all)
    if (s.protocol_version == options_.protocol_version && free_capacity(s) > 0) usable.push_back(s);
  std::vector<ServerInfo>& out = usable.empty() ? all : usable;
  std::sort(out.begin(), out.end(), [](const ServerInfo& a, const ServerInfo& b) { return a.id < b.id; });
  std::rotate(out.begin(), out.begin() + static_cast<long>(next_spread_.fetch_add(1) % out.size()), out.end());
  return out;
}

void ClientCore::handshake(uint64_t server_id) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (sessions_.count(server_id)) return;  // without waiting behind another server's handshake
  }
  std::lock_guard<std::mutex> serial(handshake_mutex_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (sessions_.count(server_id)) return;
  }
  // Retried: a request sent before the server has matched our writer would be lost.
  const auto deadline = std::chrono::steady_clock::now() + options_.connect_timeout;
  wire::Request req;
  req.kind(wire::REQUEST_HANDSHAKE);
  req.client_name(options_.name);
  wire::Reply reply;
  const auto started = std::chrono::steady_clock::now();
  for (;;) {
    Call call;
    call.control = &reply;
    send(req, call, server_id);
    try {
      wait(call, "the handshake", std::chrono::milliseconds(200));
      break;
    } catch (const TimeoutError&) {
      // A server of another protocol version cannot decode our requests (nor we its replies) when
      // the layouts differ, so it cannot say so itself; its status (a layout every version
      // shares) tells.
      uint32_t theirs = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (auto st = statuses_.find(server_id); st != statuses_.end())
          theirs = st->second.info.protocol_version;
      }
      if (theirs != 0 && theirs != options_.protocol_version &&
          std::chrono::steady_clock::now() - started >= std::chrono::seconds(1)) {
        const std::string msg =
            "the server speaks protocol version " + std::to_string(theirs) + ", this client protocol version " +
            std::to_string(options_.protocol_version) +
            ", and neither can decode the other's requests and replies; use a client and server built "
            "from the same langground release";
        throw VersionMismatchError(ErrorCode::kVersionMismatch,
                                   server_text(server_id) + " did not answer the handshake: " + msg, msg);
      }
      if (std::chrono::steady_clock::now() >= deadline)
        throw TimeoutError("timed out after " + std::to_string(options_.connect_timeout.count()) +
                           " ms waiting for the handshake reply from " + server_text(server_id));
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  sessions_[server_id] = ServerSession{reply.server_name(), reply.lease_ms(), next_seq_.load()};
  heartbeat_cv_.notify_all();
}

void ClientCore::send(wire::Request& req, Call& call, uint64_t server_id) {
  req.client_id(id_);
  req.server_id(server_id);
  req.protocol_version(options_.protocol_version);
  req.seq(next_seq_.fetch_add(1));
  call.seq = req.seq();
  call.server_id = server_id;
  call.received = 0;
  call.done = false;
  call.error = ErrorCode::kNone;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    calls_.push_back(&call);
  }
  if (!request_writer_->write(&req)) {
    std::lock_guard<std::mutex> lock(mutex_);
    calls_.erase(std::remove(calls_.begin(), calls_.end(), &call), calls_.end());
    throw Error("could not send a request to " + server_text(server_id));
  }
}

void ClientCore::call(wire::Request& req, wire::Reply& reply, uint64_t server_id, const std::string& what) {
  for (int attempt = 0;; ++attempt) {
    Call c;
    c.control = &reply;
    send(req, c, server_id);
    try {
      wait(c, what, options_.request_timeout);
      return;
    } catch (const ServerError& e) {
      // The server had expired this client's lease before a heartbeat could say so: the failed
      // call forgot the session, so one more try handshakes again.
      if (e.code() != ErrorCode::kNotConnected || attempt > 0) throw;
      handshake(server_id);
    }
  }
}

void ClientCore::forget_session(uint64_t server_id, uint64_t seq) {
  auto it = sessions_.find(server_id);
  if (it != sessions_.end() && seq >= it->second.first_seq) sessions_.erase(it);
}

void ClientCore::forget(Call& call) {
  std::lock_guard<std::mutex> lock(mutex_);
  calls_.erase(std::remove(calls_.begin(), calls_.end(), &call), calls_.end());
}

void ClientCore::send_oneway(wire::Request& req, uint64_t server_id) {
  req.client_id(id_);
  req.server_id(server_id);
  req.protocol_version(options_.protocol_version);
  req.seq(next_seq_.fetch_add(1));
  request_writer_->write(&req);
}

void ClientCore::wait(Call& call, const std::string& what_base, std::chrono::milliseconds timeout,
                      uint64_t env_id) {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool ok = wait_running_time(call.cv, lock, timeout, [&] { return call.done; });
  calls_.erase(std::remove(calls_.begin(), calls_.end(), &call), calls_.end());
  // Failure paths only assemble message text.
  auto what = [&] {
    return env_id ? what_base + " of env " + std::to_string(env_id) : what_base;
  };
  if (!ok) {
    const size_t got = call.received, want = call.expected;
    lock.unlock();
    throw TimeoutError("timed out after " + std::to_string(timeout.count()) + " ms waiting for " +
                       what() + " from " + server_text(call.server_id) + " (" + std::to_string(got) +
                       " of " + std::to_string(want) + " replies arrived)");
  }
  if (call.error != ErrorCode::kNone) {
    const ErrorCode code = call.error;
    const std::string msg = call.message;
    if (code == ErrorCode::kNotConnected) forget_session(call.server_id, call.seq);
    lock.unlock();
    const std::string text = server_text(call.server_id) + " rejected " + what() + ": " + msg +
                             " [" + to_string(code) + "]";
    if (code == ErrorCode::kVersionMismatch) throw VersionMismatchError(code, text, msg);
    throw ServerError(code, text, msg);
  }
}

void ClientCore::heartbeat_loop() {
  wire::Request hb;
  hb.kind(wire::REQUEST_HEARTBEAT);
  std::unique_lock<std::mutex> lock(heartbeat_mutex_);
  while (!stopping_) {
    uint32_t lease = 0;
    std::vector<uint64_t> servers;
    {
      std::lock_guard<std::mutex> g(mutex_);
      for (auto& [id, s] : sessions_) {
        servers.push_back(id);
        lease = lease == 0 ? s.lease_ms : std::min(lease, s.lease_ms);
      }
    }
    const auto period = std::chrono::milliseconds(lease == 0 ? 1000 : std::max<uint32_t>(20, lease / 4));
    heartbeat_cv_.wait_for(lock, period);  // woken early by a new handshake
    if (stopping_) break;
    lock.unlock();
    for (uint64_t s : servers) send_oneway(hb, s);
    lock.lock();
  }
}

}  // namespace langground::detail
