// The server's inside (Server::Impl), shared by the files that implement it: server.cpp (start,
// stop, scenario commands on the admin thread, status and leases, the public face),
// server_dispatch.cpp (requests on the DDS receive thread) and server_workers.cpp (env commands
// on the worker threads). Not part of the API.
#pragma once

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

inline void clear_observation(wire::Observation& obs) {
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
  obs.scenario_version(0);
  obs.max_steps(0);
}

// An error or step reply sent from a buffer that last carried a create's spec must not repeat it.
inline void clear_spec(wire::EnvSpec& spec) {
  spec.width(0);
  spec.height(0);
  spec.num_actions(0);
  spec.max_steps(0);
  spec.scenario().clear();
  spec.difficulty().clear();
  spec.split().clear();
  spec.render_backend().clear();
  spec.scenario_version(0);
}

inline std::string env_text(uint64_t env_id) { return "env " + std::to_string(env_id); }

inline bool is_scenario_request(wire::RequestKind k) {
  return k >= wire::REQUEST_SCENARIO_LIST && k <= wire::REQUEST_SCENARIO_DELETE;
}

inline constexpr int kMaxAdminBacklog = 64;

// A scenario command waiting for the admin thread (null: stop).
struct AdminTask {
  wire::Request request;
  SampleIdentity request_id;
};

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

}  // namespace langground::service
