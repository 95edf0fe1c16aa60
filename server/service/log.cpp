#include "server/service/log.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

namespace langground::service {

void log_line(const std::string& text) {
  static std::mutex mutex;
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const int ms = static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &tm);
  std::lock_guard<std::mutex> lock(mutex);
  std::fprintf(stderr, "[langground-server %s.%03d] %s\n", stamp, ms, text.c_str());
  std::fflush(stderr);
}

}  // namespace langground::service
