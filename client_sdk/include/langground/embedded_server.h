// A langground server running inside the calling process. It uses DDS exactly like a remote
// server (clients find it through its status), so code written for remote servers runs unchanged.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace langground {

namespace service {
class Server;
}

struct EmbeddedServerOptions {
  int domain = 0;
  int workers = 0;      // 0: one per hardware thread
  int max_envs = 1024;
  int lease_ms = 10000;
  int status_ms = 1000;
  std::string name;          // empty: "langground@<host>:<pid>"
  std::string profile_file;  // empty: loopback only
  std::string profile_name;  // participant profile in profile_file; empty: the file's default
  // Scenarios (as langground-server's --scenario-dir, --allow-edit, --editor-token).
  std::string scenario_dir;  // empty: in memory only
  bool allow_edit = false;
  std::string editor_token;
};

class EmbeddedServer {
 public:
  // Throws langground::Error with the reason if the server cannot start.
  explicit EmbeddedServer(const EmbeddedServerOptions& options = {});
  ~EmbeddedServer();
  EmbeddedServer(const EmbeddedServer&) = delete;
  EmbeddedServer& operator=(const EmbeddedServer&) = delete;

  uint64_t id() const;
  const std::string& name() const;

 private:
  std::unique_ptr<service::Server> server_;
};

}  // namespace langground
