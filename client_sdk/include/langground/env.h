// One remote env with Gymnasium-like semantics: reset() starts an episode, step(action) applies
// one action; both return the observation, reward, terminated/truncated and info (success,
// ground truth). The returned reference stays valid until the next call on this Env.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "langground/types.h"

namespace langground {

namespace detail {
class ClientCore;
struct EnvState;
}

class Env {
 public:
  Env(Env&&) noexcept;
  Env& operator=(Env&&) noexcept;
  ~Env();  // close()

  // A new episode; with a seed the episode is a pure function of (options, seed), without one
  // the env's own RNG stream continues.
  const StepResult& reset(std::optional<uint64_t> seed = std::nullopt);
  // Throws ServerError for an invalid action, a step before reset or after the episode ended.
  const StepResult& step(int action);
  // Frees the env on the server (errors are swallowed: the server reclaims it anyway).
  void close();

  bool is_open() const;
  uint64_t id() const;
  uint64_t server_id() const;
  const EnvSpec& spec() const;

 private:
  friend class Client;
  friend class VectorEnv;  // closes its envs one request per server
  explicit Env(std::unique_ptr<detail::EnvState> state);
  std::unique_ptr<detail::EnvState> state_;
};

}  // namespace langground
