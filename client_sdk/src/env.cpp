#include "langground/env.h"

#include "client_sdk/src/client_core.h"
#include "langground/errors.h"

namespace langground {

Env::Env(std::unique_ptr<detail::EnvState> state) : state_(std::move(state)) {}
Env::Env(Env&&) noexcept = default;
Env& Env::operator=(Env&& other) noexcept {
  if (this != &other) {
    close();
    state_ = std::move(other.state_);
  }
  return *this;
}
Env::~Env() { close(); }

bool Env::is_open() const { return state_ && state_->open; }
uint64_t Env::id() const { return state_ ? state_->env_id : 0; }
uint64_t Env::server_id() const { return state_ ? state_->server_id : 0; }
const EnvSpec& Env::spec() const {
  if (!state_) throw Error("Env::spec: this Env was moved from");
  return state_->spec;
}

namespace {

void require_open(const detail::EnvState* s, const char* what) {
  if (!s) throw Error(std::string("Env::") + what + ": this Env was moved from");
  if (!s->open) throw Error(std::string("Env::") + what + ": env " + std::to_string(s->env_id) + " is closed");
}

}  // namespace

// Sends the env's prepared one-command request and waits for its reply.
static const StepResult& round_trip(detail::EnvState& s, const std::string& what) {
  s.call.results = &s.result;
  s.call.expected = 1;
  s.core->send(s.request, s.call, s.server_id);
  s.core->wait(s.call, what, s.core->options().request_timeout, s.env_id);
  return s.result;
}

const StepResult& Env::reset(std::optional<uint64_t> seed) {
  require_open(state_.get(), "reset");
  detail::EnvState& s = *state_;
  wire::EnvCommand& c = s.request.envs()[0];
  c.reset(true);
  c.has_seed(seed.has_value());
  c.seed(seed.value_or(0));
  c.action(0);
  c.autoreset(false);
  static const std::string what = "the reset";
  return round_trip(s, what);
}

const StepResult& Env::step(int action) {
  require_open(state_.get(), "step");
  detail::EnvState& s = *state_;
  wire::EnvCommand& c = s.request.envs()[0];
  c.reset(false);
  c.has_seed(false);
  c.action(action);
  c.autoreset(false);
  // The message text is assembled only on failure paths inside wait(): no allocation per step.
  static const std::string what = "the step";
  return round_trip(s, what);
}

void Env::close() {
  if (!state_ || !state_->open) return;
  detail::EnvState& s = *state_;
  s.open = false;
  try {
    wire::Request req;
    req.kind(wire::REQUEST_CLOSE_ENV);
    req.envs().resize(1);
    req.envs()[0].env_id(s.env_id);
    detail::Call call;
    call.expected = 1;
    s.core->send(req, call, s.server_id);
    s.core->wait(call, "closing env " + std::to_string(s.env_id), std::chrono::milliseconds(2000));
  } catch (const std::exception&) {
    // The server frees it anyway when this client disconnects or its lease expires.
  }
}

}  // namespace langground
