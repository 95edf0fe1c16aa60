#include "trainer/policy/train_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/trainer/test_dirs.h"
#include "trainer/policy/a3c_config.h"

namespace langground::trainer {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TrainLog, WriterStartsWithTheHeaderAndReaderReadsItsRowsBack) {
  testing::TempDir tmp;
  const std::string path = tmp.path + "/train_log.csv";
  {
    TrainLogWriter log(path, 0);
    log.append({5.04, 320, 2, 19, 0.1158, 0.2632, 63.6, 1.0986});
    log.append({10.05, 800, 5, 66, 0.0394, 0.1970, 95.8, 1.0971});
  }
  EXPECT_EQ(slurp(path), std::string(kTrainLogHeader) +
                             "\n5.04,320,2,19,0.1158,0.2632,63.6,1.0986\n10.05,800,5,66,0.0394,0.1970,95.8,1.0971\n");
  const std::vector<TrainLogRow> rows = read_train_log(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].env_steps, 800);
  EXPECT_EQ(rows[1].updates, 5);
  EXPECT_EQ(rows[1].episodes, 66);
  EXPECT_DOUBLE_EQ(rows[1].train_accuracy, 0.1970);
  EXPECT_DOUBLE_EQ(rows[1].policy_entropy, 1.0971);
}

TEST(TrainLog, ResumeKeepsTheCheckpointsRowsAndUpgradesAnOldHeader) {
  testing::TempDir tmp;
  const std::string path = tmp.path + "/train_log.csv";
  const std::string old_header = "wall_s,env_steps,updates,episodes,mean_reward,train_accuracy,steps_per_s";
  {
    std::ofstream out(path);
    out << old_header << "\n1.00,160,5,160,0.2000,0.3000,160.0\n2.00,320,10,300,0.2000,0.3000,160.0\n3.00,4";
  }
  {
    TrainLogWriter log(path, 160);  // the checkpoint covers 160 steps: the 320-step row and the cut row go
    log.append({4.0, 480, 15, 400, 0.25, 0.35, 150.0, 1.05});
  }
  EXPECT_EQ(slurp(path), std::string(kTrainLogHeader) +
                             "\n1.00,160,5,160,0.2000,0.3000,160.0\n4.00,480,15,400,0.2500,0.3500,150.0,1.0500\n");
  const std::vector<TrainLogRow> rows = read_train_log(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].env_steps, 160);
  EXPECT_EQ(rows[0].policy_entropy, 0.0);  // the older row has no entropy field
  EXPECT_EQ(rows[1].env_steps, 480);
}

TEST(TrainLog, AResumeWithoutALogStartsOneWithTheHeader) {
  testing::TempDir tmp;
  const std::string path = tmp.path + "/train_log.csv";  // a checkpoint copied into a new directory
  {
    TrainLogWriter log(path, 160);
    log.append({4.0, 320, 10, 300, 0.25, 0.35, 150.0, 1.05});
  }
  EXPECT_EQ(slurp(path), std::string(kTrainLogHeader) + "\n4.00,320,10,300,0.2500,0.3500,150.0,1.0500\n");
  ASSERT_EQ(read_train_log(path).size(), 1u);
  {
    TrainLogWriter log(path, 320);  // and a log with rows is appended to, not given a second header
    log.append({5.0, 480, 15, 400, 0.25, 0.35, 150.0, 1.05});
  }
  ASSERT_EQ(read_train_log(path).size(), 2u);
  EXPECT_EQ(read_train_log(path)[1].env_steps, 480);
}

TEST(TrainLog, AnUnwritablePathIsNamedAndAMissingLogReadsEmpty) {
  try {
    TrainLogWriter log("/nonexistent-dir/train_log.csv", 0);
    FAIL() << "a log in a missing directory was opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/train_log.csv"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(read_train_log("/nonexistent-dir/train_log.csv").empty());
  EXPECT_NO_THROW(prepare_train_log_for_resume("/nonexistent-dir/train_log.csv", 100));
}

TEST(A3CConfigTest, RecordsEverySettingAndNamesABadOne) {
  A3CConfig c;
  c.threads_per_worker = 1;
  c.lr_schedule = "linear";
  const nlohmann::json j = nlohmann::json::parse(c.to_json());
  EXPECT_EQ(j.at("threads_per_worker"), 1);
  EXPECT_EQ(j.at("lr_schedule"), "linear");
  EXPECT_EQ(j.at("envs_per_worker"), c.envs_per_worker);
  EXPECT_DOUBLE_EQ(j.at("tau").get<double>(), c.tau);
  EXPECT_EQ(j.at("update_order"), "arrival");
  EXPECT_DOUBLE_EQ(j.at("target_coef").get<double>(), 0.0);
  EXPECT_EQ(j.size(), 19u);
  c.threads_per_worker = -2;
  try {
    c.validate();
    FAIL() << "a negative thread count was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("threads_per_worker = -2"), std::string::npos) << e.what();
  }
  c.threads_per_worker = 0;
  for (double every : {0.0, -1.0, std::nan("")}) {  // a log row every 50 ms, or none
    c.log_every_s = every;
    EXPECT_THROW(c.validate(), std::invalid_argument) << every;
  }
  c.log_every_s = 0.2;
  EXPECT_NO_THROW(c.validate());
  c.update_order = "fifo";
  try {
    c.validate();
    FAIL() << "an unknown update order was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("update_order = fifo: expected arrival or rounds"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace langground::trainer
