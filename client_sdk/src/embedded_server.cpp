#include "langground/embedded_server.h"

#include "langground/errors.h"
#include "server/service/server.h"

namespace langground {

EmbeddedServer::EmbeddedServer(const EmbeddedServerOptions& o) {
  service::ServerOptions so;
  so.transport.domain = o.domain;
  so.transport.profile_file = o.profile_file;
  so.transport.profile_name = o.profile_name;
  so.workers = o.workers;
  so.max_envs = o.max_envs;
  so.lease_ms = o.lease_ms;
  so.status_ms = o.status_ms;
  so.name = o.name;
  so.scenario_dir = o.scenario_dir;
  so.allow_edit = o.allow_edit;
  so.editor_token = o.editor_token;
  so.quiet = true;
  try {
    server_ = std::make_unique<service::Server>(so);
  } catch (const std::exception& e) {
    throw Error(std::string("cannot start the embedded langground server on DDS domain ") +
                std::to_string(o.domain) + ": " + e.what());
  }
}

EmbeddedServer::~EmbeddedServer() = default;
uint64_t EmbeddedServer::id() const { return server_->id(); }
const std::string& EmbeddedServer::name() const { return server_->name(); }

}  // namespace langground
