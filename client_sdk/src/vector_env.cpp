#include "langground/vector_env.h"

#include <algorithm>
#include <chrono>
#include <map>

#include "client_sdk/src/client_core.h"
#include "langground/errors.h"

namespace langground {

namespace detail {

// One request per (server, chunk of at most kMaxBatch envs).
struct Group {
  uint64_t server_id = 0;
  wire::Request request;
  std::vector<uint32_t> index;  // item -> env index
  Call call;
};

struct VectorEnvState {
  std::shared_ptr<ClientCore> core;
  std::vector<Env> envs;
  std::vector<StepResult> results;
  std::vector<std::unique_ptr<Group>> groups;
  bool autoreset = true;
};

}  // namespace detail

namespace {
constexpr size_t kMaxBatch = 256;  // the server's default per-request limit
}

VectorEnv::VectorEnv(Client& client, const std::vector<EnvOptions>& options, bool autoreset)
    : state_(std::make_unique<detail::VectorEnvState>()) {
  auto& st = *state_;
  st.core = client.core();
  st.autoreset = autoreset;
  if (options.empty()) throw Error("VectorEnv: no envs requested");
  for (const EnvOptions& o : options) st.envs.push_back(client.make_env(o));
  st.results.resize(st.envs.size());
  std::map<uint64_t, std::vector<uint32_t>> by_server;
  for (size_t i = 0; i < st.envs.size(); ++i)
    by_server[st.envs[i].server_id()].push_back(static_cast<uint32_t>(i));
  for (auto& [server, members] : by_server) {
    for (size_t first = 0; first < members.size(); first += kMaxBatch) {
      auto g = std::make_unique<detail::Group>();
      g->server_id = server;
      g->request.kind(wire::REQUEST_STEP);
      const size_t n = std::min(kMaxBatch, members.size() - first);
      g->request.envs().resize(n);
      for (size_t k = 0; k < n; ++k) {
        const uint32_t i = members[first + k];
        g->index.push_back(i);
        g->request.envs()[k].env_id(st.envs[i].id());
      }
      g->call.results = st.results.data();
      g->call.index_map = g->index.data();
      g->call.expected = n;
      st.groups.push_back(std::move(g));
    }
  }
}

VectorEnv VectorEnv::make(Client& client, int count, const EnvOptions& base, bool autoreset) {
  if (count <= 0) throw Error("VectorEnv::make: count " + std::to_string(count) + " is not positive");
  std::vector<ServerInfo> servers;
  if (base.server_id == 0 && client.embedded_server_id() == 0) servers = client.core()->servers_for_spread();
  std::vector<EnvOptions> list(count, base);
  for (int i = 0; i < count; ++i) {
    list[i].seed = base.seed + static_cast<uint64_t>(i);
    if (!servers.empty()) list[i].server_id = servers[i % servers.size()].id;
  }
  return VectorEnv(client, list, autoreset);
}

VectorEnv::VectorEnv(VectorEnv&&) noexcept = default;
VectorEnv& VectorEnv::operator=(VectorEnv&& other) noexcept {
  if (this != &other) {
    close();  // the batched close, not one request per env
    state_ = std::move(other.state_);
  }
  return *this;
}
VectorEnv::~VectorEnv() { close(); }

size_t VectorEnv::size() const { return state_ ? state_->envs.size() : 0; }
const Env& VectorEnv::env(size_t i) const { return state_->envs.at(i); }

namespace {

// Sends every group's request, then waits for all of them; the first error is thrown after every
// reply has arrived (so none is left in flight).
void run_batch(detail::VectorEnvState& st, const std::string& what) {
  size_t sent = 0;
  try {
    for (; sent < st.groups.size(); ++sent) {
      auto& g = *st.groups[sent];
      st.core->send(g.request, g.call, g.server_id);
    }
  } catch (...) {
    // The groups already sent must not be written into once this returns.
    for (size_t k = 0; k < sent; ++k) st.core->forget(st.groups[k]->call);
    throw;
  }
  std::exception_ptr first;
  for (auto& g : st.groups) {
    try {
      st.core->wait(g->call, what, st.core->options().request_timeout);
    } catch (const ServerError& e) {
      if (!first) {
        const uint32_t item = g->call.error_item;
        const std::string where =
            item < g->index.size() ? " (VectorEnv index " + std::to_string(g->index[item]) + ")" : "";
        first = std::make_exception_ptr(ServerError(e.code(), e.what() + where, e.server_message()));
      }
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (first) std::rethrow_exception(first);
}

}  // namespace

const std::vector<StepResult>& VectorEnv::reset(std::optional<uint64_t> seed) {
  auto& st = *state_;
  for (auto& g : st.groups) {
    for (size_t k = 0; k < g->index.size(); ++k) {
      wire::EnvCommand& c = g->request.envs()[k];
      c.reset(true);
      c.has_seed(seed.has_value());
      c.seed(seed.value_or(0) + g->index[k]);
      c.action(0);
      c.autoreset(false);
    }
  }
  static const std::string what = "a batched reset";
  run_batch(st, what);
  return st.results;
}

const std::vector<StepResult>& VectorEnv::step(const std::vector<int>& actions) {
  auto& st = *state_;
  if (actions.size() != st.envs.size())
    throw Error("VectorEnv::step: " + std::to_string(actions.size()) + " actions for " +
                std::to_string(st.envs.size()) + " envs");
  for (auto& g : st.groups) {
    for (size_t k = 0; k < g->index.size(); ++k) {
      wire::EnvCommand& c = g->request.envs()[k];
      c.reset(false);
      c.has_seed(false);
      c.action(actions[g->index[k]]);
      c.autoreset(st.autoreset);
    }
  }
  static const std::string what = "a batched step";
  run_batch(st, what);
  return st.results;
}

void VectorEnv::close() {
  if (!state_) return;
  auto& st = *state_;
  std::vector<std::unique_ptr<detail::Group>> closing;
  for (const auto& g : st.groups) {
    auto c = std::make_unique<detail::Group>();
    c->server_id = g->server_id;
    c->request.kind(wire::REQUEST_CLOSE_ENV);
    for (uint32_t i : g->index)
      if (st.envs[i].is_open()) {
        c->request.envs().emplace_back().env_id(st.envs[i].id());
        st.envs[i].state_->open = false;
      }
    c->call.expected = c->request.envs().size();
    if (c->call.expected > 0) closing.push_back(std::move(c));
  }
  size_t sent = 0;
  try {
    for (; sent < closing.size(); ++sent) {
      detail::Group& c = *closing[sent];
      st.core->send(c.request, c.call, c.server_id);
    }
  } catch (const std::exception&) {
    // The server frees them anyway when this client disconnects or its lease expires.
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(2000);  // for all of them
  for (size_t k = 0; k < sent; ++k) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    try {
      st.core->wait(closing[k]->call, "closing envs", std::max(left, std::chrono::milliseconds(0)));
    } catch (const std::exception&) {
    }
  }
}

}  // namespace langground
