// The langground-render command line: usage errors exit with 2 and say what is wrong; a valid
// run writes the PNG (and per-step frames) and prints the ground truth.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

namespace {

struct Result {
  int code;
  std::string out;
};

Result run_cli(const std::string& args) {
  const std::string cmd = std::string(LANGGROUND_RENDER_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string temp(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / ("langground_cli_" + name)).string();
}

TEST(RenderCli, BadUsageExitsWith2) {
  const std::pair<const char*, const char*> cases[] = {
      {"--difficulty easy", "--out"},
      {"--out x.png --backend vulkan", "'vulkan'"},
      {"--out x.png --difficulty extreme", "extreme"},
      {"--out x.png --steps 2,5", "action 5"},
      {"--out x.png --steps 2,x", "'x'"},
      {"--out x.png --width 4", "4x225"},
      {"--out x.png --frobnicate 1", "--frobnicate"},
      {"--out x.png --objects BlueTorch,RedCard", "2 classes"},
      {"--out x.png --objects BlueTorch,RedCard,GreenArmor,TallGreenColumn,Nope", "'Nope'"},
      {"--out x.png --seed", "needs a value"},
  };
  for (const auto& [args, expect] : cases) {
    const Result r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << args << "\n" << r.out;
  }
}

TEST(RenderCli, WritesFrameAndGroundTruth) {
  const std::string out = temp("frame.png");
  const Result r = run_cli("--difficulty medium --seed 7 --split test --width 64 --height 64 --backend software "
                           "--steps 2,2,0 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("instruction: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("agent: x="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("object 4: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("correct slot: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step 3: action 0"), std::string::npos) << r.out;
  const cv::Mat img = cv::imread(out);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 64);
  EXPECT_EQ(img.rows, 64);
}

TEST(RenderCli, PlacesChosenObjectsAndWritesStepFrames) {
  const std::string out = temp("objects.png"), dir = temp("frames");
  std::filesystem::remove_all(dir);
  const Result r = run_cli("--objects RedCard,BlueTorch,GreenArmor,TallGreenColumn,ShortRedColumn --correct 1 "
                           "--steps 1,1 --frames " + dir + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("object 0: RedCard"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("object 1: BlueTorch        x=256.000 y=448.000  <- correct"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("correct slot: 1"), std::string::npos) << r.out;
  for (const char* f : {"step_000.png", "step_001.png", "step_002.png"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(dir) / "step_003.png"));
  const cv::Mat first = cv::imread((std::filesystem::path(dir) / "step_000.png").string());
  const cv::Mat last = cv::imread(out);
  ASSERT_EQ(first.size(), cv::Size(400, 225));
  EXPECT_GT(cv::norm(first, last, cv::NORM_L1), 0.0);  // the agent turned
}

}  // namespace
