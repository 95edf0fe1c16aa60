// A DDS domain private to this process among the langground processes on this host (trainers
// with an embedded server, test processes): domains go in pairs (d, d + 1), and a pair is reserved
// by holding a lock file for it until the process ends, however it ends.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace langground::service {

constexpr int kPrivateDomainFirst = 20, kPrivateDomainPairs = 100;  // domains 20..219

// The first free pair from `hint` on (wrapping), reserved for the rest of the process; returns its
// first domain. Throws std::runtime_error naming the range when every pair is taken.
inline int reserve_private_domain_pair(unsigned hint) {
  std::string unopened;  // the last lock file that could not be opened, and why
  for (int k = 0; k < kPrivateDomainPairs; ++k) {
    const int d = kPrivateDomainFirst + 2 * static_cast<int>((hint + static_cast<unsigned>(k)) % kPrivateDomainPairs);
    const std::string path = "/tmp/langground-domain-" + std::to_string(d) + ".lock";
    const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) {
      unopened = path + ": " + std::strerror(errno);
      continue;
    }
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open (and locked) until exit
    close(fd);
  }
  throw std::runtime_error("no free private DDS domain pair in " + std::to_string(kPrivateDomainFirst) + ".." +
                           std::to_string(kPrivateDomainFirst + 2 * kPrivateDomainPairs - 1) +
                           (unopened.empty() ? " (each held by a running langground process: /tmp/langground-domain-*.lock)"
                                             : " (cannot open " + unopened + ")") +
                           "; pass --domain N to choose one");
}

}  // namespace langground::service
