#include "trainer/output_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/trainer/test_dirs.h"

namespace langground::trainer {
namespace {

TEST(OutputDir, CreatesMissingParentsAndAcceptsAnExistingDirectory) {
  testing::TempDir tmp;
  const std::string nested = tmp.path + "/runs/easy/draw";
  ensure_output_dir(nested, "run");
  EXPECT_TRUE(std::filesystem::is_directory(nested));
  EXPECT_NO_THROW(ensure_output_dir(nested, "run"));
}

TEST(OutputDir, AFileInTheWayIsAnErrorNamingThePath) {
  testing::TempDir tmp;
  const std::string file = tmp.path + "/taken";
  std::ofstream(file) << "not a directory\n";
  for (const std::string& path : {file, file + "/below"}) {
    try {
      ensure_output_dir(path, "report");
      FAIL() << "'" << path << "' was accepted as a directory";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("report"), std::string::npos) << m;
      EXPECT_NE(m.find(path), std::string::npos) << m;
    }
  }
  EXPECT_THROW(ensure_output_dir("", "run"), std::runtime_error);
}

}  // namespace
}  // namespace langground::trainer
