// Timestamped log lines on stderr, one call = one line, safe from any thread.
#pragma once

#include <string>

namespace langground::service {
void log_line(const std::string& text);
}
