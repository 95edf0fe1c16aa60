#include "langground/client.h"

#include <cmath>

#include "client_sdk/src/client_core.h"

namespace langground {

using detail::ClientCore;

Client::Client(const ClientOptions& options) : core_(std::make_shared<ClientCore>(options)) {}
Client::~Client() = default;
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;

std::vector<ServerInfo> Client::servers() const { return core_->servers(); }
std::vector<ServerInfo> Client::wait_for_servers(size_t count, std::chrono::milliseconds timeout) {
  return core_->wait_for_servers(count, timeout);
}
void Client::handshake(uint64_t server_id) { core_->handshake(server_id); }
uint64_t Client::id() const { return core_->id(); }
int Client::domain() const { return core_->options().domain; }
const ClientOptions& Client::options() const { return core_->options(); }
uint64_t Client::embedded_server_id() const { return core_->embedded_server_id(); }

Env Client::make_env(const EnvOptions& o) {
  const uint64_t server = core_->choose_server(o.server_id);
  wire::Request req;
  req.kind(wire::REQUEST_CREATE_ENV);
  wire::CreateEnvArgs& a = req.create();
  a.scenario(o.scenario);
  a.difficulty(o.difficulty);
  a.split(o.split);
  a.seed(o.seed);
  a.width(o.width < 0 ? 0u : static_cast<uint32_t>(o.width));
  a.height(o.height < 0 ? 0u : static_cast<uint32_t>(o.height));
  a.render_backend(o.render_backend);
  a.has_living_reward(o.living_reward.has_value());
  a.living_reward(o.living_reward.value_or(0.0));
  wire::Reply reply;
  const std::string what = "creating a " + std::to_string(o.width) + "x" + std::to_string(o.height) + " '" +
                           o.scenario + "' env (" + o.difficulty + ", " + o.split + ", seed " +
                           std::to_string(o.seed) + ")";
  core_->call(req, reply, server, what);

  auto st = std::make_unique<detail::EnvState>();
  st->core = core_;
  st->env_id = reply.env_id();
  st->server_id = server;
  const wire::EnvSpec& s = reply.spec();
  st->spec.width = static_cast<int>(s.width());
  st->spec.height = static_cast<int>(s.height());
  st->spec.num_actions = static_cast<int>(s.num_actions());
  st->spec.max_steps = static_cast<int>(s.max_steps());
  st->spec.scenario = s.scenario();
  st->spec.difficulty = s.difficulty();
  st->spec.split = s.split();
  st->spec.render_backend = s.render_backend();
  st->spec.scenario_version = s.scenario_version();
  st->request.kind(wire::REQUEST_STEP);
  st->request.envs().resize(1);
  st->request.envs()[0].env_id(st->env_id);
  st->result.observation.rgb.reserve(static_cast<size_t>(s.width()) * s.height() * 3);
  return Env(std::move(st));
}

}  // namespace langground
