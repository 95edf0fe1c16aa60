#include "trainer/dataset.h"

#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "tests/trainer/test_dirs.h"

namespace langground::trainer {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;

DatasetInfo small_info() {
  DatasetInfo info;
  info.scenario = "benchmark";
  info.difficulty = "medium";
  info.seed = 7;
  info.channels = 3;
  info.height = 4;
  info.width = 5;
  return info;
}

std::vector<uint8_t> frame_of(int k, size_t bytes) {
  std::vector<uint8_t> f(bytes);
  for (size_t i = 0; i < bytes; ++i) f[i] = uint8_t(k * 31 + i * 7);
  return f;
}

std::string write_dataset(const std::string& dir, int frames) {
  DatasetWriter w(dir, small_info());
  for (int k = 0; k < frames; ++k) w.append(frame_of(k, w.info().frame_bytes()).data());
  w.end_episode();
  w.finish();
  return dir;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Fnv1a64, KnownVectors) {
  // Published FNV-1a 64 test vectors.
  EXPECT_EQ(fnv1a64_update(kFnv1a64Offset, "", 0), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64_update(kFnv1a64Offset, "a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64_update(kFnv1a64Offset, "foobar", 6), 0x85944171f73967e8ull);
  // Streaming equals one shot.
  EXPECT_EQ(fnv1a64_update(fnv1a64_update(kFnv1a64Offset, "foo", 3), "bar", 3),
            0x85944171f73967e8ull);
}

TEST(Dataset, RoundTrip) {
  TempDir tmp;
  const std::string dir = write_dataset(tmp.path + "/d", 6);
  DatasetReader r(dir);
  EXPECT_EQ(r.size(), 6);
  EXPECT_EQ(r.info().episodes, 1);
  EXPECT_EQ(r.info().seed, 7u);
  EXPECT_EQ(r.info().difficulty, "medium");
  EXPECT_EQ(r.info().height, 4);
  EXPECT_EQ(r.info().width, 5);
  for (int k = 0; k < 6; ++k) {
    const auto want = frame_of(k, r.info().frame_bytes());
    EXPECT_TRUE(std::equal(want.begin(), want.end(), r.frame(k))) << "frame " << k;
  }
  EXPECT_THROW(r.frame(6), std::out_of_range);
  // Only the final directory is left behind.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.path)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

TEST(Dataset, InterruptedWriterLeavesNothing) {
  TempDir tmp;
  {
    DatasetWriter w(tmp.path + "/d", small_info());
    w.append(frame_of(0, w.info().frame_bytes()).data());
    EXPECT_TRUE(fs::exists(w.temp_dir()));
  }  // destroyed without finish(), as when collection is interrupted
  EXPECT_FALSE(fs::exists(tmp.path + "/d"));
  EXPECT_TRUE(fs::is_empty(tmp.path));
}

TEST(Dataset, RefusesToOverwriteUnlessAsked) {
  TempDir tmp;
  write_dataset(tmp.path + "/d", 2);
  EXPECT_NE(error_of([&] { DatasetWriter w(tmp.path + "/d", small_info()); }).find("already exists"),
            std::string::npos);
  {
    DatasetWriter w(tmp.path + "/d", small_info(), /*overwrite=*/true);
    for (int k = 0; k < 3; ++k) w.append(frame_of(k + 10, w.info().frame_bytes()).data());
    w.finish();
  }
  DatasetReader r(tmp.path + "/d");
  EXPECT_EQ(r.size(), 3);
}

TEST(Dataset, EmptyDatasetIsAnError) {
  TempDir tmp;
  DatasetWriter w(tmp.path + "/d", small_info());
  EXPECT_THROW(w.finish(), std::runtime_error);
}

TEST(Dataset, MissingParentDirectory) {
  TempDir tmp;
  const std::string msg = error_of([&] { DatasetWriter w(tmp.path + "/no/such/d", small_info()); });
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST(Dataset, CorruptFrameIsDetected) {
  TempDir tmp;
  const std::string dir = write_dataset(tmp.path + "/d", 4);
  {
    std::fstream f(dir + "/frames.u8", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(17);
    f.put(char(0x5a ^ 0xff));
  }
  const std::string msg = error_of([&] { DatasetReader r(dir); });
  EXPECT_NE(msg.find("checksum mismatch"), std::string::npos) << msg;
  EXPECT_NE(msg.find("frames.u8"), std::string::npos) << msg;
  // Without verification it opens (for quick inspection).
  EXPECT_NO_THROW(DatasetReader(dir, /*verify_checksum=*/false));
}

TEST(Dataset, TruncatedFramesFile) {
  TempDir tmp;
  const std::string dir = write_dataset(tmp.path + "/d", 4);
  fs::resize_file(dir + "/frames.u8", 100);
  const std::string msg = error_of([&] { DatasetReader r(dir); });
  EXPECT_NE(msg.find("100 bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("240 bytes"), std::string::npos) << msg;
}

TEST(Dataset, BadManifests) {
  TempDir tmp;
  const std::string dir = write_dataset(tmp.path + "/d", 2);
  auto with_manifest = [&](const std::string& text) {
    std::ofstream(dir + "/manifest.json") << text;
    return error_of([&] { DatasetReader r(dir); });
  };
  EXPECT_NE(with_manifest("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(with_manifest(R"({"format": "other", "version": 1})").find("\"other\""), std::string::npos);
  EXPECT_NE(with_manifest(R"({"format": "langground-frames", "version": 1})").find("\"scenario\""),
            std::string::npos);
  const std::string wrong_type = with_manifest(
      R"({"format": "langground-frames", "version": 1, "scenario": "b", "difficulty": "m",
          "seed": 1, "episodes": 1, "frames": "two", "channels": 3, "height": 4, "width": 5})");
  EXPECT_NE(wrong_type.find("\"frames\""), std::string::npos) << wrong_type;
  EXPECT_NE(error_of([&] { DatasetReader r(tmp.path + "/missing"); }).find("not a directory"),
            std::string::npos);
  fs::remove(dir + "/manifest.json");
  EXPECT_NE(error_of([&] { DatasetReader r(dir); }).find("manifest.json"), std::string::npos);
}

}  // namespace
}  // namespace langground::trainer
