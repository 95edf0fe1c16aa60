// run.json as a resume reads it back: the record, the encoder fingerprint, and which changes a
// resume refuses (another task or latent) or notes (another living reward).
#include "trainer/policy/run_record.h"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/trainer/test_dirs.h"
#include "trainer/policy/run_lock.h"

namespace langground::trainer {
namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

RunRecord latent_run() {
  RunRecord r;
  r.label = "beta-DRAW, beta = 1";
  r.encoder = "draw";
  r.encoder_checkpoint = "b1/draw.pt";
  r.encoder_fingerprint = "00000000000000aa";
  r.difficulty = "easy";
  r.scenario = "benchmark";
  r.seed = 1;
  r.living_reward = -0.005;
  return r;
}

std::string refusal(const RunRecord& recorded, const RunRecord& now) {
  try {
    check_resume(recorded, now, "runs/a");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RunRecord, FingerprintsTellFilesApartByContentNotPath) {
  testing::TempDir tmp;
  write(tmp.path + "/a", "weights");
  write(tmp.path + "/b", "weights");
  write(tmp.path + "/c", "weightz");
  write(tmp.path + "/empty", "");
  EXPECT_EQ(file_fingerprint(tmp.path + "/a"), file_fingerprint(tmp.path + "/b"));
  EXPECT_NE(file_fingerprint(tmp.path + "/a"), file_fingerprint(tmp.path + "/c"));
  EXPECT_EQ(file_fingerprint(tmp.path + "/empty"), "cbf29ce484222325");  // FNV-1a's offset basis
  EXPECT_EQ(file_fingerprint(tmp.path + "/a").size(), 16u);
  // Past one read buffer (64 KiB), every byte still counts.
  std::string big(200000, 'x');
  write(tmp.path + "/big1", big);
  big[150000] = 'y';
  write(tmp.path + "/big2", big);
  EXPECT_NE(file_fingerprint(tmp.path + "/big1"), file_fingerprint(tmp.path + "/big2"));
  try {
    file_fingerprint(tmp.path + "/missing");
    ADD_FAILURE() << "a missing file was fingerprinted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.path + "/missing"), std::string::npos) << e.what();
  }
}

TEST(RunRecord, ReadsWhatTrainPolicyWritesAndOlderRecords) {
  testing::TempDir tmp;
  EXPECT_FALSE(read_run_record(tmp.path + "/run.json").has_value());
  write(tmp.path + "/run.json", R"({"label": "A3C-GA", "encoder": "conv", "encoder_checkpoint": "",
    "encoder_fingerprint": "", "difficulty": "medium", "scenario": "benchmark", "scenario_file": "",
    "living_reward": -0.005, "seed": 7, "env_steps": 100})");
  std::optional<RunRecord> r = read_run_record(tmp.path + "/run.json");
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->label, "A3C-GA");
  EXPECT_EQ(r->difficulty, "medium");
  EXPECT_EQ(r->seed, 7u);
  EXPECT_DOUBLE_EQ(r->living_reward, -0.005);
  // A record from before the living reward and the fingerprint were kept: 0 and unknown.
  write(tmp.path + "/run.json", R"({"label": "x", "encoder": "draw", "difficulty": "easy", "seed": 1})");
  r = read_run_record(tmp.path + "/run.json");
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->living_reward, 0.0);
  EXPECT_EQ(r->encoder_fingerprint, "");
  // Not a record: named, with what to do.
  write(tmp.path + "/run.json", R"({"seed": "one"})");
  try {
    read_run_record(tmp.path + "/run.json");
    ADD_FAILURE() << "a bad record was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.path + "/run.json"), std::string::npos) << e.what();
  }
  // A negative seed is not read as a huge one.
  write(tmp.path + "/run.json", R"({"label": "x", "seed": -1})");
  try {
    read_run_record(tmp.path + "/run.json");
    ADD_FAILURE() << "a negative seed was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("its \"seed\" is -1, not an unsigned integer"), std::string::npos) << e.what();
  }
}

TEST(RunRecord, AResumeKeepsTheTaskAndTheLatent) {
  const RunRecord run = latent_run();
  EXPECT_TRUE(check_resume(run, run, "runs/a").empty());
  RunRecord moved = run;  // the same checkpoint under another path
  moved.encoder_checkpoint = "../elsewhere/draw.pt";
  EXPECT_EQ(refusal(run, moved), "");

  RunRecord other = run;
  other.encoder_fingerprint = "00000000000000bb";
  other.encoder_checkpoint = "b20/draw.pt";
  std::string m = refusal(run, other);
  EXPECT_NE(m.find("b20/draw.pt"), std::string::npos) << m;
  EXPECT_NE(m.find("b1/draw.pt"), std::string::npos) << m;
  EXPECT_NE(m.find("--init-policy runs/a/policy.pt"), std::string::npos) << m;

  RunRecord medium = run;  // two changes, both named
  medium.difficulty = "medium";
  medium.seed = 2;
  m = refusal(run, medium);
  EXPECT_NE(m.find("--difficulty 'medium' (the run has 'easy')"), std::string::npos) << m;
  EXPECT_NE(m.find("--seed 2 (the run has 1)"), std::string::npos) << m;

  RunRecord conv = run;
  conv.encoder = "conv";
  conv.encoder_fingerprint = "";
  EXPECT_NE(refusal(run, conv).find("--encoder 'conv'"), std::string::npos);
  RunRecord scenario = run;
  scenario.scenario_file = "my.json";
  EXPECT_NE(refusal(run, scenario).find("--scenario-file 'my.json'"), std::string::npos);

  // An older record without a fingerprint cannot tell checkpoints apart: no refusal on it.
  RunRecord old = run;
  old.encoder_fingerprint = "";
  EXPECT_EQ(refusal(old, other), "");
}

TEST(RunRecord, AnotherLivingRewardIsNotedNotRefused) {
  const RunRecord run = latent_run();
  RunRecord zero = run;
  zero.living_reward = 0;
  const std::vector<std::string> notes = check_resume(run, zero, "runs/a");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("runs/a was trained with living reward -0.005 so far; it goes on with 0"), std::string::npos)
      << notes[0];
}

// One training process per run directory: a second is refused by name until the first lets go.
TEST(RunDirLock, ASecondHolderIsRefusedUntilTheFirstEnds) {
  testing::TempDir tmp;
  {
    RunDirLock first(tmp.path);
    try {
      RunDirLock second(tmp.path);
      ADD_FAILURE() << "a held run directory was locked twice";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("'" + tmp.path + "' is in use"), std::string::npos) << m;
      EXPECT_NE(m.find("(pid " + std::to_string(::getpid()) + ")"), std::string::npos) << m;
    }
  }
  EXPECT_NO_THROW(RunDirLock again(tmp.path));
  try {
    RunDirLock missing(tmp.path + "/no-such-dir");
    ADD_FAILURE() << "a missing directory was locked";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.path + "/no-such-dir/.lock"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace langground::trainer
