// A client process for the reclaim tests: connects to a server, opens envs, steps them once,
// prints "READY" and then waits to be killed. With a fifth argument "reconnect" it stops itself
// instead (SIGSTOP) and, once continued (its lease expired meanwhile), creates and steps a new env
// ("RECONNECTED", exit 0) and then steps an old one (gone: "OLD <error code>").
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "langground/langground.h"

int main(int argc, char** argv) {
  if (argc != 4 && !(argc == 5 && std::string(argv[4]) == "reconnect")) {
    std::fprintf(stderr, "usage: %s DOMAIN SERVER_ID ENVS [reconnect]\n", argv[0]);
    return 2;
  }
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  unsetenv("ROS_DISCOVERY_SERVER");
  langground::ClientOptions co;
  co.domain = std::atoi(argv[1]);
  co.name = "child-client";
  langground::Client client(co);
  langground::EnvOptions eo;
  eo.server_id = std::stoull(argv[2]);
  std::vector<langground::Env> envs;
  for (int i = 0; i < std::atoi(argv[3]); ++i) {
    eo.seed = static_cast<uint64_t>(i);
    envs.push_back(client.make_env(eo));
    envs.back().reset();
    envs.back().step(2);
  }
  std::printf("READY\n");
  std::fflush(stdout);
  if (argc == 4)
    for (;;) pause();
  raise(SIGSTOP);
  int rc = 0;
  try {  // first, before a heartbeat has told the client its lease is gone
    langground::Env fresh = client.make_env(eo);
    fresh.reset();
    fresh.step(2);
    std::printf("RECONNECTED\n");
  } catch (const std::exception& e) {
    std::printf("ERROR %s\n", e.what());
    rc = 1;
  }
  try {
    envs.front().step(2);
    std::printf("OLD stepped\n");
  } catch (const langground::ServerError& e) {
    std::printf("OLD %s\n", langground::to_string(e.code()));
  }
  return rc;
}
