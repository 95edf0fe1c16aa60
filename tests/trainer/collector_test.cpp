#include "trainer/collector.h"

#include <array>
#include <vector>

#include <gtest/gtest.h>

#include "tests/trainer/test_dirs.h"

namespace langground::trainer {
namespace {
using testing::TempDir;

// A small deterministic world: the frame encodes (episode, step, heading, position), and an
// episode ends after `length` steps or when the agent has moved forward `goal` times.
class ToySource : public FrameSource {
 public:
  ToySource(int length, int goal, size_t frame_bytes) : length_(length), goal_(goal), bytes_(frame_bytes) {}
  void reset(uint8_t* frame) override {
    ++episode_;
    step_ = heading_ = forward_ = 0;
    draw(frame);
  }
  bool step(int action, uint8_t* frame) override {
    EXPECT_GE(action, 0);
    EXPECT_LT(action, 3);
    ++counts_[size_t(action)];
    actions_.push_back(action);
    if (action == 0) heading_ = (heading_ + 7) % 8;
    if (action == 1) heading_ = (heading_ + 1) % 8;
    if (action == 2) ++forward_;
    ++step_;
    draw(frame);
    return step_ >= length_ || forward_ >= goal_;
  }
  std::array<int, 3> counts_{};
  std::vector<int> actions_;
  int episode_ = 0;

 private:
  void draw(uint8_t* frame) const {
    for (size_t i = 0; i < bytes_; ++i)
      frame[i] = uint8_t(episode_ * 17 + step_ * 5 + heading_ * 3 + forward_ + int(i));
  }
  int length_, goal_;
  size_t bytes_;
  int step_ = 0, heading_ = 0, forward_ = 0;
};

DatasetInfo toy_info() {
  DatasetInfo info;
  info.height = 2;
  info.width = 3;
  return info;
}

TEST(Collector, RecordsEveryFrameOfEveryEpisode) {
  TempDir tmp;
  ToySource source(/*length=*/6, /*goal=*/1000, 18);
  DatasetWriter writer(tmp.path + "/d", toy_info());
  CollectOptions o;
  o.episodes = 5;
  o.max_steps = 30;
  int calls = 0;
  const CollectStats s = collect_frames(source, writer, o, [&](const CollectStats&) { ++calls; });
  writer.finish();
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(s.episodes, 5);
  EXPECT_EQ(s.frames, 5 * 7);  // the reset frame + 6 steps, each episode
  DatasetReader r(tmp.path + "/d");
  EXPECT_EQ(r.size(), 35);
  EXPECT_EQ(r.info().episodes, 5);
  // Frame 7 is the reset frame of episode 2: episode*17 + i.
  EXPECT_EQ(r.frame(7)[0], uint8_t(2 * 17));
}

TEST(Collector, StopsAtTheSourceDoneOrTheStepCap) {
  TempDir tmp;
  ToySource ends_early(/*length=*/100, /*goal=*/2, 18);
  DatasetWriter w1(tmp.path + "/a", toy_info());
  CollectOptions o;
  o.episodes = 3;
  o.max_steps = 10;
  o.forward_prob = 1.0;  // every action is forward: done after 2 steps
  EXPECT_EQ(collect_frames(ends_early, w1, o).frames, 3 * 3);
  ToySource never_ends(/*length=*/1000, /*goal=*/1000, 18);
  DatasetWriter w2(tmp.path + "/b", toy_info());
  o.forward_prob = 0.0;
  EXPECT_EQ(collect_frames(never_ends, w2, o).frames, 3 * 11);
  for (int a : never_ends.actions_) EXPECT_NE(a, 2);
}

TEST(ExplorationPolicy, ForwardBiasAndRuns) {
  ExplorationPolicy p(/*seed=*/3, /*forward_prob=*/0.5, /*max_run=*/4);
  std::array<int, 3> counts{};
  int changes = 0, prev = -1, run = 0, longest = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const int a = p.next_action(3);
    ++counts[size_t(a)];
    if (a != prev) {
      ++changes;
      run = 0;
    }
    longest = std::max(longest, ++run);
    prev = a;
  }
  // Runs are drawn with forward probability 0.5 and mean length 2.5, so about half of all
  // actions are forward and the two turns share the rest.
  EXPECT_NEAR(counts[2] / double(n), 0.5, 0.03);
  EXPECT_NEAR(counts[0] / double(counts[0] + counts[1]), 0.5, 0.04);
  EXPECT_LT(changes, n / 2);  // actions repeat in runs
  EXPECT_GE(longest, 4);
  // Same seed, same actions; another seed, other actions.
  ExplorationPolicy a(11), b(11), c(12);
  std::vector<int> sa, sb, sc;
  for (int i = 0; i < 100; ++i) {
    sa.push_back(a.next_action(3));
    sb.push_back(b.next_action(3));
    sc.push_back(c.next_action(3));
  }
  EXPECT_EQ(sa, sb);
  EXPECT_NE(sa, sc);
}

TEST(ExplorationPolicy, RejectsBadSettings) {
  EXPECT_THROW(ExplorationPolicy(0, 1.5), std::invalid_argument);
  EXPECT_THROW(ExplorationPolicy(0, 0.5, 0), std::invalid_argument);
}

TEST(ResizeRgbToChw, PlanesAndAreaAverage) {
  // 2x4 RGB image -> 1x2: each output pixel averages a 2x2 block.
  std::vector<uint8_t> rgb(2 * 4 * 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      uint8_t* p = &rgb[size_t((y * 4 + x) * 3)];
      p[0] = uint8_t(10 * x);
      p[1] = uint8_t(100 + y * 20);
      p[2] = 200;
    }
  std::vector<uint8_t> chw(3 * 1 * 2);
  resize_rgb_to_chw(rgb.data(), 2, 4, 1, 2, chw.data());
  EXPECT_EQ(chw[0], 5);    // R of (0,0): mean of 0, 10
  EXPECT_EQ(chw[1], 25);   // R of (0,1): mean of 20, 30
  EXPECT_EQ(chw[2], 110);  // G plane
  EXPECT_EQ(chw[4], 200);  // B plane
}

}  // namespace
}  // namespace langground::trainer
