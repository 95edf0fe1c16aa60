#include "trainer/dataset.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace langground::trainer {
namespace fs = std::filesystem;
namespace {

constexpr const char* kFormat = "langground-frames";
constexpr int kVersion = 1;
constexpr const char* kFramesFile = "frames.u8";
constexpr const char* kManifestFile = "manifest.json";

std::string errno_text() { return std::strerror(errno); }

void write_all(int fd, const void* data, size_t n, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error("dataset: cannot write " + path + ": " + errno_text());
    p += w;
    n -= size_t(w);
  }
}

void fsync_path(const std::string& path, bool directory) {
  int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw std::runtime_error("dataset: cannot open " + path + " to sync: " + errno_text());
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error("dataset: fsync failed on " + path + ": " + errno_text());
}

std::string parent_of(const std::string& dir) {
  fs::path p = fs::absolute(fs::path(dir)).parent_path();
  return p.empty() ? std::string(".") : p.string();
}

// Unique per process and per writer, so two writers never share a temporary directory.
std::string temp_name(const std::string& dir) {
  static std::atomic<int> counter{0};
  fs::path p(dir);
  std::string base = p.filename().string();
  if (base.empty()) base = p.parent_path().filename().string();
  return (p.parent_path() / (base + ".tmp-" + std::to_string(::getpid()) + "-" +
                             std::to_string(counter++)))
      .string();
}

template <typename T>
T require(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.contains(key))
    throw std::runtime_error("dataset: " + path + " has no field \"" + key + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error("dataset: " + path + " field \"" + key +
                             "\" has the wrong type: " + j.at(key).dump());
  }
}

}  // namespace

uint64_t fnv1a64_update(uint64_t state, const void* data, size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    state ^= p[i];
    state *= 1099511628211ull;
  }
  return state;
}

std::string checksum_hex(uint64_t value) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(value));
  return buf;
}

// ---------------------------------------------------------------------------------------------
DatasetWriter::DatasetWriter(std::string dir, const DatasetInfo& info, bool overwrite)
    : dir_(std::move(dir)), info_(info), overwrite_(overwrite) {
  if (dir_.empty()) throw std::invalid_argument("dataset: the output directory name is empty");
  if (info_.channels <= 0 || info_.height <= 0 || info_.width <= 0)
    throw std::invalid_argument("dataset: bad frame shape " + std::to_string(info_.channels) +
                                "x" + std::to_string(info_.height) + "x" +
                                std::to_string(info_.width));
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  if (fs::exists(dir_) && !overwrite_)
    throw std::runtime_error("dataset: " + dir_ + " already exists (remove it or pass --force)");
  std::string parent = parent_of(dir_);
  if (!fs::is_directory(parent))
    throw std::runtime_error("dataset: the parent directory " + parent + " does not exist");
  info_.frames = 0;
  info_.episodes = 0;
  info_.checksum = kFnv1a64Offset;
  tmp_dir_ = temp_name(dir_);
  std::error_code ec;
  if (!fs::create_directory(tmp_dir_, ec) || ec)
    throw std::runtime_error("dataset: cannot create " + tmp_dir_ + ": " +
                             (ec ? ec.message() : std::string("it already exists")));
  std::string frames_path = tmp_dir_ + "/" + kFramesFile;
  fd_ = ::open(frames_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd_ < 0) {
    std::string err = errno_text();
    fs::remove_all(tmp_dir_, ec);
    throw std::runtime_error("dataset: cannot create " + frames_path + ": " + err);
  }
}

DatasetWriter::~DatasetWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!finished_) {
    std::error_code ec;
    fs::remove_all(tmp_dir_, ec);
  }
}

void DatasetWriter::append(const uint8_t* frame) {
  if (finished_) throw std::logic_error("dataset: append() after finish()");
  const size_t n = info_.frame_bytes();
  write_all(fd_, frame, n, tmp_dir_ + "/" + kFramesFile);
  info_.checksum = fnv1a64_update(info_.checksum, frame, n);
  ++info_.frames;
}

void DatasetWriter::finish() {
  if (finished_) throw std::logic_error("dataset: finish() called twice");
  if (info_.frames == 0) throw std::runtime_error("dataset: no frames were written to " + dir_);
  if (::fsync(fd_) != 0) throw std::runtime_error("dataset: fsync failed: " + errno_text());
  ::close(fd_);
  fd_ = -1;

  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["scenario"] = info_.scenario;
  j["difficulty"] = info_.difficulty;
  j["seed"] = info_.seed;
  j["episodes"] = info_.episodes;
  j["frames"] = info_.frames;
  j["channels"] = info_.channels;
  j["height"] = info_.height;
  j["width"] = info_.width;
  j["layout"] = "NCHW uint8";
  j["frames_file"] = kFramesFile;
  j["checksum"] = {{"algorithm", "fnv1a64"}, {"value", checksum_hex(info_.checksum)}};
  const std::string manifest = tmp_dir_ + "/" + kManifestFile;
  {
    std::ofstream out(manifest);
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error("dataset: cannot write " + manifest);
  }
  fsync_path(manifest, false);
  fsync_path(tmp_dir_, true);

  std::error_code ec;
  std::string old;
  if (fs::exists(dir_)) {
    if (!overwrite_) throw std::runtime_error("dataset: " + dir_ + " appeared while writing");
    old = temp_name(dir_) + ".old";
    fs::rename(dir_, old, ec);
    if (ec) throw std::runtime_error("dataset: cannot move the old " + dir_ + " away: " + ec.message());
  }
  fs::rename(tmp_dir_, dir_, ec);
  if (ec) throw std::runtime_error("dataset: cannot rename " + tmp_dir_ + " to " + dir_ + ": " +
                                   ec.message());
  fsync_path(parent_of(dir_), true);
  finished_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

// ---------------------------------------------------------------------------------------------
DatasetInfo read_manifest(const std::string& dir) {
  if (!fs::is_directory(dir))
    throw std::runtime_error("dataset: " + dir + " is not a directory");
  const std::string path = dir + "/" + kManifestFile;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("dataset: cannot open " + path);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("dataset: " + path + " is not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error("dataset: " + path + " is not a JSON object");
  const std::string format = require<std::string>(j, "format", path);
  if (format != kFormat)
    throw std::runtime_error("dataset: " + path + " has format \"" + format + "\", expected \"" +
                             kFormat + "\"");
  const int version = require<int>(j, "version", path);
  if (version != kVersion)
    throw std::runtime_error("dataset: " + path + " has version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(kVersion));
  DatasetInfo info;
  info.scenario = require<std::string>(j, "scenario", path);
  info.difficulty = require<std::string>(j, "difficulty", path);
  info.seed = require<uint64_t>(j, "seed", path);
  info.episodes = require<int64_t>(j, "episodes", path);
  info.frames = require<int64_t>(j, "frames", path);
  info.channels = require<int>(j, "channels", path);
  info.height = require<int>(j, "height", path);
  info.width = require<int>(j, "width", path);
  if (info.frames <= 0)
    throw std::runtime_error("dataset: " + path + " has frames = " + std::to_string(info.frames));
  if (info.channels <= 0 || info.height <= 0 || info.width <= 0)
    throw std::runtime_error("dataset: " + path + " has a bad frame shape " +
                             std::to_string(info.channels) + "x" + std::to_string(info.height) +
                             "x" + std::to_string(info.width));
  if (!j.contains("checksum") || !j["checksum"].is_object())
    throw std::runtime_error("dataset: " + path + " has no checksum object");
  const std::string algo = require<std::string>(j["checksum"], "algorithm", path);
  if (algo != "fnv1a64")
    throw std::runtime_error("dataset: " + path + " uses checksum algorithm \"" + algo +
                             "\", expected \"fnv1a64\"");
  const std::string value = require<std::string>(j["checksum"], "value", path);
  try {
    size_t used = 0;
    info.checksum = std::stoull(value, &used, 16);
    if (used != value.size()) throw std::invalid_argument(value);
  } catch (const std::exception&) {
    throw std::runtime_error("dataset: " + path + " has a malformed checksum \"" + value + "\"");
  }
  return info;
}

DatasetReader::DatasetReader(const std::string& dir, bool verify_checksum)
    : dir_(dir), info_(read_manifest(dir)) {
  const std::string path = dir + "/" + kFramesFile;
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error("dataset: cannot open " + path + ": " + errno_text());
  struct stat st {};
  ::fstat(fd, &st);
  const size_t expected = size_t(info_.frames) * info_.frame_bytes();
  if (size_t(st.st_size) != expected) {
    ::close(fd);
    throw std::runtime_error("dataset: " + path + " has " + std::to_string(st.st_size) +
                             " bytes, the manifest promises " + std::to_string(info_.frames) +
                             " frames = " + std::to_string(expected) + " bytes");
  }
  void* p = ::mmap(nullptr, expected, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) throw std::runtime_error("dataset: cannot map " + path + ": " + errno_text());
  data_ = static_cast<const uint8_t*>(p);
  mapped_bytes_ = expected;
  if (verify_checksum) {
    ::madvise(p, expected, MADV_SEQUENTIAL);
    const uint64_t sum = fnv1a64_update(kFnv1a64Offset, data_, expected);
    if (sum != info_.checksum) {
      ::munmap(p, expected);
      data_ = nullptr;
      throw std::runtime_error("dataset: checksum mismatch in " + path + ": file has " +
                               checksum_hex(sum) + ", manifest says " +
                               checksum_hex(info_.checksum) + " (the dataset is corrupt)");
    }
    ::madvise(p, expected, MADV_RANDOM);
  }
}

DatasetReader::~DatasetReader() {
  if (data_) ::munmap(const_cast<uint8_t*>(data_), mapped_bytes_);
}

const uint8_t* DatasetReader::frame(int64_t i) const {
  if (i < 0 || i >= info_.frames)
    throw std::out_of_range("dataset: frame " + std::to_string(i) + " out of range [0, " +
                            std::to_string(info_.frames) + ")");
  return data_ + size_t(i) * info_.frame_bytes();
}

}  // namespace langground::trainer
