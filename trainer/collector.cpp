#include "trainer/collector.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace langground::trainer {

ExplorationPolicy::ExplorationPolicy(uint64_t seed, double forward_prob, int max_run)
    : rng_(seed), forward_prob_(forward_prob), max_run_(max_run) {
  if (!(forward_prob >= 0.0 && forward_prob <= 1.0))
    throw std::invalid_argument("collect: forward probability must be in [0, 1], got " +
                                std::to_string(forward_prob));
  if (max_run < 1)
    throw std::invalid_argument("collect: max run length must be >= 1, got " +
                                std::to_string(max_run));
}

int ExplorationPolicy::next_action(int num_actions) {
  if (remaining_ == 0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int forward = num_actions - 1;
    if (num_actions < 3 || u(rng_) < forward_prob_) {
      current_ = forward;
    } else {
      current_ = std::uniform_int_distribution<int>(0, forward - 1)(rng_);
    }
    remaining_ = std::uniform_int_distribution<int>(1, max_run_)(rng_);
  }
  --remaining_;
  return current_;
}

CollectStats collect_frames(FrameSource& source, DatasetWriter& writer,
                            const CollectOptions& options,
                            const std::function<void(const CollectStats&)>& progress) {
  if (options.episodes <= 0)
    throw std::invalid_argument("collect: episodes must be > 0, got " +
                                std::to_string(options.episodes));
  if (options.max_steps <= 0)
    throw std::invalid_argument("collect: max steps must be > 0, got " +
                                std::to_string(options.max_steps));
  // The policy draws from its own stream, apart from the env seeded with the same number.
  ExplorationPolicy policy(options.seed ^ 0x9e3779b97f4a7c15ull, options.forward_prob, options.max_run);
  std::vector<uint8_t> frame(writer.info().frame_bytes());
  CollectStats stats;
  for (int64_t e = 0; e < options.episodes; ++e) {
    policy.begin_episode();
    source.reset(frame.data());
    writer.append(frame.data());
    ++stats.frames;
    for (int64_t s = 0; s < options.max_steps; ++s) {
      const bool done = source.step(policy.next_action(source.num_actions()), frame.data());
      writer.append(frame.data());
      ++stats.frames;
      if (done) break;
    }
    writer.end_episode();
    ++stats.episodes;
    if (progress) progress(stats);
  }
  return stats;
}

void resize_rgb_to_chw(const uint8_t* rgb, int in_h, int in_w, int out_h, int out_w,
                       uint8_t* chw) {
  cv::Mat src(in_h, in_w, CV_8UC3, const_cast<uint8_t*>(rgb));
  cv::Mat dst;
  if (in_h == out_h && in_w == out_w) {
    dst = src;
  } else {
    cv::resize(src, dst, cv::Size(out_w, out_h), 0, 0, cv::INTER_AREA);
  }
  const size_t plane = size_t(out_h) * size_t(out_w);
  for (int y = 0; y < out_h; ++y) {
    const uint8_t* row = dst.ptr<uint8_t>(y);
    for (int x = 0; x < out_w; ++x) {
      const size_t i = size_t(y) * out_w + x;
      chw[i] = row[3 * x];
      chw[plane + i] = row[3 * x + 1];
      chw[2 * plane + i] = row[3 * x + 2];
    }
  }
}

}  // namespace langground::trainer
