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

TEST(OutputDir, AnOutputFilesFolderIsMadeAndABareNameNeedsNone) {
  testing::TempDir tmp;
  ensure_output_file_dir(tmp.path + "/probes/v40/probe.json", "probe result");
  EXPECT_TRUE(std::filesystem::is_directory(tmp.path + "/probes/v40"));
  EXPECT_FALSE(std::filesystem::exists(tmp.path + "/probes/v40/probe.json"));  // the file is the caller's
  EXPECT_NO_THROW(ensure_output_file_dir("probe.json", "probe result"));
  std::ofstream(tmp.path + "/taken") << "not a directory\n";
  try {
    ensure_output_file_dir(tmp.path + "/taken/probe.json", "probe result");
    FAIL() << "a file was accepted as the result's folder";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("probe result"), std::string::npos) << m;
    EXPECT_NE(m.find(tmp.path + "/taken"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace langground::trainer
