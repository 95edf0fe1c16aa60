// N envs, possibly on several servers, stepped as one batch: one request per server carries the
// actions of all its envs, and the replies are gathered into one vector.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "langground/client.h"
#include "langground/types.h"

namespace langground {

namespace detail {
struct VectorEnvState;
}

class VectorEnv {
 public:
  // Creates one env per entry of `envs`. With autoreset an env whose episode ends is reset at
  // once by the server: its result carries the finished step's reward and flags and the new
  // episode's first observation.
  VectorEnv(Client& client, const std::vector<EnvOptions>& envs, bool autoreset = true);
  // `count` envs like `base`, env i seeded base.seed + i; spread over all known servers unless
  // base.server_id names one.
  static VectorEnv make(Client& client, int count, const EnvOptions& base, bool autoreset = true);
  VectorEnv(VectorEnv&&) noexcept;
  VectorEnv& operator=(VectorEnv&&) noexcept;
  ~VectorEnv();

  size_t size() const;
  // Resets every env (env i with seed + i when a seed is given).
  const std::vector<StepResult>& reset(std::optional<uint64_t> seed = std::nullopt);
  // actions.size() must equal size(). Throws ServerError (naming the env index) on any error.
  const std::vector<StepResult>& step(const std::vector<int>& actions);
  // Frees every env with one request per server, all waited for together (at most ~2 s when a
  // server is gone, not 2 s per env); errors are swallowed as Env::close does. The destructor
  // calls it.
  void close();

  const Env& env(size_t i) const;

 private:
  std::unique_ptr<detail::VectorEnvState> state_;
};

}  // namespace langground
