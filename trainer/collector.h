// Frame collection for the representation dataset: an exploring policy drives any frame source
// (the client SDK's envs in `langground-train collect`, a synthetic source in tests) and every
// observed frame is streamed into a DatasetWriter.
#pragma once

#include <cstdint>
#include <functional>
#include <random>

#include "trainer/dataset.h"

namespace langground::trainer {

// Where frames come from. Frames are planar CHW uint8 at the dataset's shape
// (use resize_rgb_to_chw() to adapt interleaved RGB frames of another size).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Starts an episode and writes its first frame.
  virtual void reset(uint8_t* frame) = 0;
  // Applies `action` and writes the next frame; returns true when the episode has ended
  // (the frame written is then the last one of the episode).
  virtual bool step(int action, uint8_t* frame) = 0;
  virtual int num_actions() const { return 3; }  // 0 = turn left, 1 = turn right, 2 = forward
};

// The exploring policy: an action is drawn (forward with probability forward_prob, otherwise a
// turn, left or right with equal odds) and held for a run of 1..max_run steps drawn uniformly.
// Runs of turns sweep the view across the room; the forward bias carries the agent towards and
// into the objects, so close-up and reached-object frames are in the data, not only the spawn
// view. Deterministic for its seed.
class ExplorationPolicy {
 public:
  ExplorationPolicy(uint64_t seed, double forward_prob = 0.5, int max_run = 4);
  void begin_episode() { remaining_ = 0; }
  int next_action(int num_actions);

 private:
  std::mt19937_64 rng_;
  double forward_prob_;
  int max_run_;
  int current_ = 0;
  int remaining_ = 0;
};

struct CollectOptions {
  int64_t episodes = 1000;
  int64_t max_steps = 30;  // per episode, in case the source never ends one
  uint64_t seed = 0;       // the policy's seed
  double forward_prob = 0.5;
  int max_run = 4;
};

struct CollectStats {
  int64_t episodes = 0;
  int64_t frames = 0;
};

// Runs options.episodes episodes and appends every frame (reset frame included) to `writer`;
// does not call writer.finish(). `progress` (optional) is called after each episode.
CollectStats collect_frames(FrameSource& source, DatasetWriter& writer,
                            const CollectOptions& options,
                            const std::function<void(const CollectStats&)>& progress = {});

// Interleaved RGB (row-major, 3 bytes per pixel) of any size -> planar CHW at out_h x out_w,
// area-averaged as the reference pipeline does.
void resize_rgb_to_chw(const uint8_t* rgb, int in_h, int in_w, int out_h, int out_w,
                       uint8_t* chw);

}  // namespace langground::trainer
