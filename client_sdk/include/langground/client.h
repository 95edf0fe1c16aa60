// Connection to the langground simulation service on one DDS domain: finds servers from their
// status, does the protocol handshake, creates envs. One Client (one DDS participant) serves any
// number of envs on any number of servers and may be used from several threads.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "langground/env.h"
#include "langground/errors.h"
#include "langground/types.h"

namespace langground {

namespace detail {
class ClientCore;
}

struct ClientOptions {
  int domain = 0;                 // DDS domain id, 0..232
  std::string profile_file;       // Fast DDS XML for multi-host; empty: loopback only
  std::string profile_name;       // participant profile in profile_file (empty: its default)
  std::string name;               // shown in server logs; empty: "client@<host>:<pid>"
  std::chrono::milliseconds connect_timeout{10000};  // finding a server, handshake
  std::chrono::milliseconds request_timeout{10000};  // create, reset, step, close
  uint32_t protocol_version = kProtocolVersion;      // only tests change this
  // Start a server inside this process on `domain` (used like a remote one).
  bool embedded_server = false;
  int embedded_workers = 0;
  // The embedded server's scenarios besides the benchmark, as langground-server --scenario-dir
  // loads them: one JSON file per scenario, named after it. Empty: the benchmark alone.
  std::string embedded_scenario_dir;
  // Sent with scenario edits to a server started with --editor-token (empty: none).
  std::string editor_token;
};

class Client {
 public:
  explicit Client(const ClientOptions& options = {});
  ~Client();  // disconnects from every server (its envs there are closed)
  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;

  // Servers whose status arrived recently.
  std::vector<ServerInfo> servers() const;
  // Waits until at least `count` servers are known; throws TimeoutError otherwise.
  std::vector<ServerInfo> wait_for_servers(size_t count, std::chrono::milliseconds timeout);
  // Protocol handshake with a server (done implicitly by make_env). Throws VersionMismatchError
  // when the server speaks another protocol version.
  void handshake(uint64_t server_id);

  // Creates an env on options.server_id (0: the client's embedded server if it has one, else the
  // known server of this protocol version with the most free capacity).
  Env make_env(const EnvOptions& options);

  // Scenarios on a server (server_id 0: as for make_env). Errors are ServerError with the
  // server's message: kScenarioNotFound, kScenarioExists, kScenarioReadOnly, kScenarioInvalid
  // (every offending field and value), kPermissionDenied (edits need --allow-edit, or
  // --editor-token and ClientOptions::editor_token). A change gives the scenario a new version;
  // running envs adopt it at their next reset.
  std::vector<ScenarioInfo> list_scenarios(uint64_t server_id = 0);
  std::string get_scenario(const std::string& name, uint64_t server_id = 0);  // the JSON document
  // A copy of `from` named `name` (version 1).
  ScenarioInfo create_scenario(const std::string& name, const std::string& from = "benchmark",
                               uint64_t server_id = 0);
  // Creates or replaces the scenario a complete JSON document names.
  ScenarioInfo apply_scenario(const std::string& json, uint64_t server_id = 0);
  // Edits fields; all are checked together and any error changes nothing.
  ScenarioInfo set_scenario(const std::string& name, const std::vector<FieldEdit>& edits,
                            uint64_t server_id = 0);
  void delete_scenario(const std::string& name, uint64_t server_id = 0);

  uint64_t id() const;
  int domain() const;
  const ClientOptions& options() const;
  // The embedded server's id (0 when there is none).
  uint64_t embedded_server_id() const;

  const std::shared_ptr<detail::ClientCore>& core() const { return core_; }

 private:
  std::shared_ptr<detail::ClientCore> core_;
};

}  // namespace langground
