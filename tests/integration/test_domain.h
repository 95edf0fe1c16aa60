// A DDS domain id private to this test process: derived from the pid, made unique among
// concurrent test processes by holding a lock file for it. Also scrubs the environment variables
// that would make Fast DDS leave loopback (a profile file, a discovery server).
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace langground::testing {

inline void scrub_dds_environment() {
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  unsetenv("ROS_DISCOVERY_SERVER");
  unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
}

// Domains 20..219 are handed out; `offset` picks further ones for tests needing several.
inline int private_domain(int offset = 0) {
  scrub_dds_environment();
  static int base = -1;
  if (base < 0) {
    const int start = static_cast<int>(getpid() % 100) * 2;
    for (int k = 0; k < 100 && base < 0; ++k) {
      const int d = 20 + (start + 2 * k) % 200;  // pairs: d and d + 1
      const std::string path = "/tmp/langground-test-domain-" + std::to_string(d) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_RDWR, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) base = d;  // kept open (and locked) until exit
      else close(fd);
    }
    if (base < 0) throw std::runtime_error("no free DDS test domain in 20..219");
  }
  return base + offset;
}

}  // namespace langground::testing
