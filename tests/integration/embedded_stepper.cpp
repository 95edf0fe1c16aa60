// A trainer-like process for the pause test: an embedded server and a client that steps one env
// for SECONDS of wall time (resetting at episode ends). Prints "READY" after the first step, and
// at the end "STEPS n" (exit 0) or the error that stopped it (exit 1). Short lease and request
// timeout, so that a SIGSTOP of a second or two outlasts both.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "langground/langground.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DOMAIN SECONDS\n", argv[0]);
    return 2;
  }
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  unsetenv("ROS_DISCOVERY_SERVER");
  try {
    langground::EmbeddedServerOptions so;
    so.domain = std::atoi(argv[1]);
    so.workers = 1;
    so.lease_ms = 400;
    so.status_ms = 100;
    langground::EmbeddedServer server(so);
    langground::ClientOptions co;
    co.domain = so.domain;
    co.name = "embedded-stepper";
    co.request_timeout = std::chrono::milliseconds(500);
    langground::Client client(co);
    langground::EnvOptions eo;
    eo.server_id = server.id();
    langground::Env env = client.make_env(eo);
    env.reset();
    env.step(2);
    std::printf("READY\n");
    std::fflush(stdout);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::atof(argv[2]));
    long steps = 1;
    while (std::chrono::steady_clock::now() < end) {
      if (env.step(static_cast<int>(steps % 3)).done()) env.reset();
      ++steps;
    }
    std::printf("STEPS %ld\n", steps);
    return 0;
  } catch (const std::exception& e) {
    std::printf("ERROR %s\n", e.what());
    return 1;
  }
}
