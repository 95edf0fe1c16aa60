// A DDS domain id private to this test process (server/service/private_domain.h: unique among
// concurrent langground processes by a lock file). Also scrubs the environment variables that
// would make Fast DDS leave loopback (a profile file, a discovery server).
#pragma once

#include <unistd.h>

#include <cstdlib>

#include "server/service/private_domain.h"

namespace langground::testing {

inline void scrub_dds_environment() {
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  unsetenv("ROS_DISCOVERY_SERVER");
  unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
}

// Domains 20..219 are handed out in pairs, shared with trainers' embedded servers; `offset` picks
// the pair's second domain for tests needing two.
inline int private_domain(int offset = 0) {
  scrub_dds_environment();
  static const int base = service::reserve_private_domain_pair(static_cast<unsigned>(getpid()));
  return base + offset;
}

}  // namespace langground::testing
