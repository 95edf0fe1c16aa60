#include "trainer/output_dir.h"

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace langground::trainer {

void ensure_output_dir(const std::string& path, const std::string& what) {
  if (path.empty()) throw std::runtime_error("the " + what + " directory is empty");
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error("cannot create the " + what + " directory '" + path + "': " + ec.message());
  if (!std::filesystem::is_directory(path, ec))
    throw std::runtime_error("cannot use '" + path + "' as the " + what + " directory: it is not a directory");
}

void ensure_output_file_dir(const std::string& file, const std::string& what) {
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  if (!parent.empty()) ensure_output_dir(parent.string(), what);
}

}  // namespace langground::trainer
