// The langground simulation service: hosts envs for DDS clients. One request topic in, one reply
// topic out, a status topic published periodically. Requests are taken on the DDS receive thread
// and handed to a pool of workers; every env lives on one worker (chosen by its slot), so its
// commands run in order without locks and a busy env never blocks envs on other workers.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "server/service/server_options.h"

namespace langground::service {

struct ServerCounters {
  int envs_open = 0;
  int capacity = 0;
  size_t clients = 0;
  uint64_t steps_served = 0;
};

class Server {
 public:
  // Loads the scenario and art and creates the DDS entities; throws std::runtime_error with the
  // reason if any of that fails. Serving starts at once.
  explicit Server(const ServerOptions& options);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Stops taking requests, finishes queued work, closes every env, deletes the participant.
  void stop();

  uint64_t id() const;
  const std::string& name() const;
  int workers() const;
  ServerCounters counters() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace langground::service
