// A compact on-disk frame dataset for training the representation models.
//
//   DIR/manifest.json  what the frames are (scenario, difficulty, seed, counts, shape, checksum)
//   DIR/frames.u8      raw uint8 frames, N x C x H x W (C = 3 colour planes), no header
//
// DatasetWriter streams frames into DIR.tmp-* and publishes the directory with one rename, so an
// interrupted run never leaves a DIR that looks complete. DatasetReader checks the manifest, the
// file size and the checksum (FNV-1a 64 of frames.u8) and memory-maps the frames.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace langground::trainer {

struct DatasetInfo {
  std::string scenario = "benchmark";
  std::string difficulty = "medium";
  uint64_t seed = 0;
  int64_t episodes = 0;  // episodes the frames came from
  int64_t frames = 0;    // N
  int channels = 3;
  int height = 64;
  int width = 64;
  uint64_t checksum = 0;  // FNV-1a 64 of frames.u8

  size_t frame_bytes() const { return size_t(channels) * size_t(height) * size_t(width); }
};

// FNV-1a 64-bit, streaming: state = fnv1a64_update(state, data, n), starting at kFnv1a64Offset.
constexpr uint64_t kFnv1a64Offset = 14695981039346656037ull;
uint64_t fnv1a64_update(uint64_t state, const void* data, size_t n);
std::string checksum_hex(uint64_t value);

class DatasetWriter {
 public:
  // `info` supplies the metadata and the frame shape; its counts and checksum are filled in here.
  // Throws if `dir` already exists (unless `overwrite`) or its parent is not writable.
  DatasetWriter(std::string dir, const DatasetInfo& info, bool overwrite = false);
  ~DatasetWriter();  // without finish(): removes the temporary directory
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // One frame of info.frame_bytes() bytes, planar CHW.
  void append(const uint8_t* frame);
  void end_episode() { ++info_.episodes; }
  // Flush, fsync, write the manifest and rename the temporary directory to `dir`.
  void finish();

  const DatasetInfo& info() const { return info_; }
  const std::string& temp_dir() const { return tmp_dir_; }

 private:
  std::string dir_, tmp_dir_;
  DatasetInfo info_;
  bool overwrite_ = false;
  bool finished_ = false;
  int fd_ = -1;
};

class DatasetReader {
 public:
  // Validates manifest.json, the size of frames.u8 and (if `verify_checksum`) its checksum;
  // throws std::runtime_error naming the file and the offending value.
  explicit DatasetReader(const std::string& dir, bool verify_checksum = true);
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  const DatasetInfo& info() const { return info_; }
  int64_t size() const { return info_.frames; }
  // Frame i, planar CHW, info().frame_bytes() bytes; valid while the reader lives.
  const uint8_t* frame(int64_t i) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  DatasetInfo info_;
  const uint8_t* data_ = nullptr;
  size_t mapped_bytes_ = 0;
};

// Reads and checks only DIR/manifest.json.
DatasetInfo read_manifest(const std::string& dir);

}  // namespace langground::trainer
