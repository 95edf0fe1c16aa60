// Parsing one integer-valued command-line flag, shared by langground-server and langground-ctl.
#pragma once

#include <stdexcept>
#include <string>

namespace langground::service {

// The whole of `text` as an integer in [lo, hi]; otherwise std::invalid_argument naming the flag,
// the text and the range.
inline long parse_integer_flag(const std::string& flag, const std::string& text, long lo, long hi) {
  size_t used = 0;
  long v = 0;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw std::invalid_argument(flag + ": '" + text + "' is not an integer");
  if (v < lo || v > hi)
    throw std::invalid_argument(flag + ": " + text + " is outside [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  return v;
}

}  // namespace langground::service
