// A client process for the reclaim test: connects to a server, opens envs, steps them once,
// prints "READY" and then waits to be killed.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "langground/langground.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DOMAIN SERVER_ID ENVS\n", argv[0]);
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
  for (;;) pause();
}
