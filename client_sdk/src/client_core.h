// The SDK's DDS side (internal): one participant, the request writer, the reply reader (filtered
// to this client's id) and the status reader; outstanding calls matched to replies by seq.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "idl/langground.h"
#include "langground/client.h"
#include "langground/embedded_server.h"
#include "langground/types.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DataWriter;
class DataReader;
}  // namespace eprosima::fastdds::dds

namespace langground::detail {

// One outstanding request. The listener fills it; the caller waits for done.
struct Call {
  uint64_t seq = 0;
  uint64_t server_id = 0;
  size_t expected = 1;
  size_t received = 0;
  StepResult* results = nullptr;          // step replies: results[index_map[item]]
  const uint32_t* index_map = nullptr;    // null: identity
  wire::Reply* control = nullptr;         // non-step replies: copied whole
  ErrorCode error = ErrorCode::kNone;
  std::string message;
  uint32_t error_item = 0;
  bool done = false;
  std::condition_variable cv;
};

struct ServerSession {
  std::string name;
  uint32_t lease_ms = 0;
  // Requests with a lower seq were sent before this session began: a kNotConnected answer to one
  // of them is about the session before, not this one.
  uint64_t first_seq = 0;
};

class ClientCore : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit ClientCore(const ClientOptions& options);
  ~ClientCore() override;

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;

  std::vector<ServerInfo> servers() const;
  std::vector<ServerInfo> wait_for_servers(size_t count, std::chrono::milliseconds timeout);
  // Picks a server (0: the embedded one when there is one, else the one of this protocol version
  // with the most free capacity) and makes sure it is handshaken.
  uint64_t choose_server(uint64_t server_id);
  void handshake(uint64_t server_id);
  std::string server_text(uint64_t server_id) const;

  // Stamps client id, server, seq and protocol version into `req` and writes it; registers
  // `call` (seq, server) before writing so no reply can be missed.
  void send(wire::Request& req, Call& call, uint64_t server_id);
  // Waits for call.done; unregisters it. Throws TimeoutError naming `what`, or ServerError. A
  // kNotConnected error also forgets the session, so the next request to that server handshakes
  // again (the server expired this client's lease, e.g. after the process was stopped).
  void wait(Call& call, const std::string& what, std::chrono::milliseconds timeout,
            uint64_t env_id = 0);
  // One request, its whole reply into `reply`: send and wait, handshaking again and retrying once
  // when the server no longer knows this client (it refused, so nothing was done). For requests
  // that need no env of the old session: creates and scenario commands.
  void call(wire::Request& req, wire::Reply& reply, uint64_t server_id, const std::string& what);
  // Unregisters a sent call that will not be waited for; no reply writes into it afterwards.
  void forget(Call& call);
  // Where envs of a VectorEnv go: the servers of this protocol version with free capacity (all
  // known ones when none has any, so the error names them), rotated so that successive calls
  // start on different servers.
  std::vector<ServerInfo> servers_for_spread();
  // Send without a reply (heartbeat, disconnect).
  void send_oneway(wire::Request& req, uint64_t server_id);

  const ClientOptions& options() const { return options_; }
  uint64_t id() const { return id_; }
  uint64_t embedded_server_id() const { return embedded_ ? embedded_->id() : 0; }

 private:
  void on_reply(const wire::Reply& r);
  // The server says it does not know this client: forgets the session the request `seq` was sent
  // in (not a newer one), so the next request handshakes again. Caller holds mutex_.
  void forget_session(uint64_t server_id, uint64_t seq);
  void heartbeat_loop();

  ClientOptions options_;
  uint64_t id_;
  std::unique_ptr<EmbeddedServer> embedded_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::DataWriter* request_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reply_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* status_reader_ = nullptr;

  std::atomic<uint64_t> next_seq_{1};
  std::atomic<uint64_t> next_spread_{0};
  mutable std::mutex mutex_;  // calls_, statuses_, sessions_
  std::condition_variable status_cv_;
  std::vector<Call*> calls_;
  struct KnownServer {
    ServerInfo info;
    std::chrono::steady_clock::time_point seen;
    uint32_t period_ms = 1000;
  };
  std::map<uint64_t, KnownServer> statuses_;
  std::map<uint64_t, ServerSession> sessions_;
  std::mutex handshake_mutex_;

  std::mutex listener_mutex_;  // the listener may run on several receive threads
  wire::Reply reply_sample_;
  wire::ServerStatus status_sample_;

  std::mutex heartbeat_mutex_;
  std::condition_variable heartbeat_cv_;
  bool stopping_ = false;
  std::thread heartbeat_thread_;
};

// Copies (swapping the frame buffer) a step reply's observation into a result.
void take_observation(wire::Observation& obs, StepResult& out);

// Translates a wire error code.
ErrorCode from_wire(wire::ErrorCode code);

struct EnvState {
  std::shared_ptr<ClientCore> core;
  uint64_t env_id = 0;
  uint64_t server_id = 0;
  EnvSpec spec;
  wire::Request request;  // reused for every reset/step
  StepResult result;
  Call call;
  bool open = true;
};

}  // namespace langground::detail
