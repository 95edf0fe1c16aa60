// The frame source `langground-train collect` records from: a benchmark env served by a
// langground server (embedded or remote), reached through the client SDK.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "trainer/collector.h"

namespace langground {
class Client;
}

namespace langground::trainer {

struct SdkSourceOptions {
  std::string scenario = "benchmark";
  std::string difficulty = "medium";  // easy | medium | hard
  std::string split = "train";        // train | test
  uint64_t seed = 0;                  // the env's episode seed
  int width = 64, height = 64;        // the dataset's frame size
  uint64_t server_id = 0;             // 0: the server with the most free capacity
};

// A FrameSource over one env created through `client` (which must outlive it); frames arrive as
// planar CHW uint8 at width x height. Throws langground::Error when the server refuses the env.
std::unique_ptr<FrameSource> make_sdk_frame_source(Client& client, const SdkSourceOptions& options);

}  // namespace langground::trainer
