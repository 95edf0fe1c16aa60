// libFuzzer target: the scenario decoder and validator must reject any input with an exception,
// never crash or hang, and whatever they accept must survive a JSON round trip unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "server/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    langground::sim::Scenario s = langground::sim::parse_scenario_json(text, "fuzz");
    const std::string once = langground::sim::scenario_to_json(s);
    const std::string twice =
        langground::sim::scenario_to_json(langground::sim::parse_scenario_json(once, "fuzz-again"));
    if (once != twice) std::abort();  // accepted scenarios must round-trip
  } catch (const std::exception&) {
    // rejected with a message: fine
  }
  return 0;
}
