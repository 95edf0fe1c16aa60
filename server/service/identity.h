// Ids and default names of the service's DDS peers (servers and SDK clients alike).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <random>
#include <string>

namespace langground::service {

// A random non-zero id, kept below 2^62 so it survives any signed 64-bit handling (e.g. content
// filter parameters). Drawn from the OS, not from any seeded stream: ids must differ between
// processes started with the same seeds.
inline uint64_t random_peer_id() {
  std::random_device rd;
  uint64_t v = 0;
  while (v == 0) v = ((static_cast<uint64_t>(rd()) << 32) ^ rd()) & ((1ull << 62) - 1);
  return v;
}

// "<prefix>@<host>:<pid>", the name a peer shows in logs when none is given.
inline std::string default_peer_name(const std::string& prefix) {
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  return prefix + "@" + host + ":" + std::to_string(getpid());
}

}  // namespace langground::service
