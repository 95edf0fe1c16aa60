// The software backend against the real engine's frame at reset of an Easy episode
// (tests/render/data/reference-easy-reset-400x225.png, from the benchmark's reference
// implementation): same state, 400x225, compared per pixel and per region. A side-by-side image
// (ours | reference | 4x difference) is written to the test's temporary directory.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "server/render/software_renderer.h"
#include "server/sim/env.h"
#include "tests/render/render_test_util.h"

namespace langground::render {
namespace {

struct Score {
  double mad[3];   // mean absolute difference per channel (R, G, B)
  double exact;    // fraction of identical pixels
  double mean_mad() const { return (mad[0] + mad[1] + mad[2]) / 3; }
};

Score compare(const cv::Mat& a, const cv::Mat& b, cv::Rect r) {
  cv::Mat d;
  cv::absdiff(a(r), b(r), d);
  const cv::Scalar m = cv::mean(d);
  int same = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) same += d.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0);
  return {{m[0], m[1], m[2]}, double(same) / r.area()};
}

class Fidelity : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::Mat bgr = cv::imread(testing::data_path("reference-easy-reset-400x225.png"), cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty()) << "cannot read the reference frame";
    ASSERT_EQ(bgr.cols, 400);
    ASSERT_EQ(bgr.rows, 225);
    cv::cvtColor(bgr, ref_, cv::COLOR_BGR2RGB);
  }
  cv::Mat render_rgb(const sim::EpisodeState& st) {
    SoftwareRenderer r(testing::assets(), testing::scenario(), 400, 225);
    cv::Mat img(225, 400, CV_8UC3);
    r.render(st, img.data);
    return img;
  }
  cv::Mat ref_;
};

TEST_F(Fidelity, ReferenceEasyResetFrame) {
  const cv::Mat ours = render_rgb(testing::reference_state());
  {
    cv::Mat diff, top, bottom, sbs;
    cv::absdiff(ours, ref_, diff);
    cv::hconcat(ours, ref_, top);
    cv::hconcat(diff * 4, cv::Mat::zeros(diff.size(), diff.type()), bottom);
    cv::vconcat(top, bottom, sbs);
    cv::cvtColor(sbs, sbs, cv::COLOR_RGB2BGR);
    cv::imwrite(::testing::TempDir() + "fidelity_side_by_side.png", sbs);
  }
  EXPECT_EQ(ours.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 35));  // the README's ceiling pixel

  struct Region {
    const char* name;
    cv::Rect rect;
    double max_mad, min_exact;
  };
  // Bounds leave a margin over the measured values (in the comments); one pixel of misalignment
  // or vanilla's banded lighting fails the wall and flat regions by far (MAD 4-15).
  const Region regions[] = {
      {"whole frame", {0, 0, 400, 225}, 1.0, 0.94},   // measured 0.78 / 96.3%
      {"ceiling", {120, 0, 160, 55}, 0.3, 0.96},      // 0.11 / 97.9%
      {"east wall", {170, 70, 130, 30}, 0.25, 0.98},  // 0.10 / 99.4%
      {"north wall", {5, 40, 55, 60}, 0.25, 0.98},    // 0.07 / 99.4%
      {"floor", {0, 160, 400, 65}, 0.7, 0.96},        // 0.41 / 97.5%
      {"objects row", {60, 90, 260, 75}, 1.2, 0.93},  // 0.92 / 94.9%: the columns, armor and card
  };
  for (const Region& r : regions) {
    const Score s = compare(ours, ref_, r.rect);
    std::printf("%-12s MAD R %.2f G %.2f B %.2f, exact %.1f%%\n", r.name, s.mad[0], s.mad[1], s.mad[2],
                100 * s.exact);
    EXPECT_LE(s.mean_mad(), r.max_mad) << r.name;
    EXPECT_GE(s.exact, r.min_exact) << r.name;
  }
}

TEST_F(Fidelity, TorchDiffersOnlyByItsAnimationPhase) {
  // The reference's BlueTorch shows frame C (the engine starts things at a random point of their
  // cycle) while frames here cycle from tic 0. Drawn at tic 8 (frame C) it matches.
  const cv::Rect torch(320, 20, 50, 150);
  sim::EpisodeState st = testing::reference_state();
  const Score at0 = compare(render_rgb(st), ref_, torch);
  st.tic = 8;
  const Score at8 = compare(render_rgb(st), ref_, torch);
  std::printf("torch box: MAD %.2f at tic 0 (frame A), %.2f at tic 8 (frame C)\n", at0.mean_mad(), at8.mean_mad());
  EXPECT_LE(at8.mean_mad(), 2.0);  // measured 1.62 (5.00 at tic 0)
  EXPECT_GT(at0.mean_mad(), 2 * at8.mean_mad());
}

TEST_F(Fidelity, SameStateThroughTheSimulator) {
  // The simulator's own Easy reset with these classes gives the same frame as the hand-built state.
  const sim::Scenario& sc = *testing::scenario();
  sim::Env env(testing::scenario(), sim::EnvConfig{});
  std::vector<int> classes;
  for (const char* n : {"BlueTorch", "ShortRedColumn", "GreenArmor", "TallGreenColumn", "RedCard"})
    classes.push_back(sc.find_class(n));
  env.reset_with_objects(classes, 0, 0);
  const cv::Mat a = render_rgb(env.state()), b = render_rgb(testing::reference_state());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace langground::render
