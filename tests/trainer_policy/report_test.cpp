// `report`'s pieces on hand-written run directories: Table 1's rows merged by label, the paper's
// numbers beside ours, the CSV, Figure 5's files, and the errors for runs it cannot read.
#include "trainer/policy/report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tests/trainer/test_dirs.h"
#include "trainer/policy/run_record.h"

namespace langground::trainer {
namespace {

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
}

// A run directory as train-policy and eval leave it: run.json, train_log.csv, eval-*.json.
std::string make_run(const std::string& root, const std::string& name, const std::string& label,
                     const std::string& difficulty) {
  const std::string dir = root + "/" + name;
  std::filesystem::create_directories(dir);
  write(dir + "/run.json", R"({"label": ")" + label + R"(", "difficulty": ")" + difficulty + R"(", "encoder": "conv"})");
  write(dir + "/train_log.csv",
        "wall_s,env_steps,updates,episodes,mean_reward,train_accuracy,steps_per_s,policy_entropy\n"
        "10,1000,5,100,-0.1,0.2,100,1.09\n20,2000,10,200,0.3,0.6,100,0.8\n");
  return dir;
}

void add_eval(const std::string& dir, const std::string& column, double accuracy, double low, double high) {
  write(dir + "/eval-" + column + ".json", R"({"accuracy": )" + std::to_string(accuracy) + R"(, "ci95": [)" +
                                               std::to_string(low) + ", " + std::to_string(high) +
                                               R"(], "episodes": 500})");
}

std::string error_of(const std::vector<std::string>& runs) {
  try {
    collect_table(runs);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Report, EasyAndMediumRunsOfOneLabelShareARowInThePapersOrder) {
  testing::TempDir tmp;
  const std::string mine = make_run(tmp.path, "mine", "my encoder", "easy");
  add_eval(mine, "easy-mt", 0.5, 0.45, 0.55);
  const std::string easy = make_run(tmp.path, "easy", "A3C-GA", "easy");
  add_eval(easy, "easy-mt", 0.98, 0.96, 0.99);
  add_eval(easy, "easy-zsl", 0.93, 0.91, 0.95);
  const std::string medium = make_run(tmp.path, "medium", "A3C-GA", "medium");
  add_eval(medium, "medium-mt", 0.7, 0.66, 0.74);
  const std::string b20 = make_run(tmp.path, "b20", "beta-DRAW, beta = 20", "easy");
  add_eval(b20, "easy-mt", 0.33, 0.29, 0.37);
  const std::string b1 = make_run(tmp.path, "b1", "beta-DRAW, beta = 1, 128x72", "easy");
  add_eval(b1, "easy-mt", 0.8, 0.76, 0.83);

  const auto rows = collect_table({mine, b20, medium, b1, easy});
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].label, "A3C-GA");  // the paper's rows and their variants first, in its order
  EXPECT_EQ(rows[1].label, "beta-DRAW, beta = 1, 128x72");
  EXPECT_EQ(rows[2].label, "beta-DRAW, beta = 20");
  EXPECT_EQ(rows[3].label, "my encoder");  // then the rest
  EXPECT_DOUBLE_EQ(rows[0].cells.at("easy-mt").accuracy, 0.98);
  EXPECT_DOUBLE_EQ(rows[0].cells.at("medium-mt").low, 0.66);
  EXPECT_EQ(rows[0].cells.at("medium-mt").episodes, 500);
  EXPECT_EQ(rows[0].cells.count("medium-zsl"), 0u);

  const std::string md = table_markdown(rows);
  EXPECT_NE(md.find("| A3C-GA | 0.98 [0.96, 0.99] (paper 1.00) | 0.93 [0.91, 0.95] (paper 0.81) | "
                    "0.70 [0.66, 0.74] (paper 0.89) | - (paper 0.75) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| my encoder | 0.50 [0.45, 0.55] | - | - | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| beta-DRAW, beta = 1, 128x72 | 0.80 [0.76, 0.83] (paper 0.76) | - (paper 0.43) |"),
            std::string::npos)
      << md;

  const std::string csv = table_csv(rows);
  EXPECT_EQ(csv.rfind("model,column,accuracy,ci_low,ci_high,episodes,paper\n", 0), 0u) << csv;
  EXPECT_NE(csv.find("\"A3C-GA\",medium-zsl,,,,,0.75\n"), std::string::npos) << csv;  // the paper's cell alone
  EXPECT_NE(csv.find("\"my encoder\",easy-mt,0.5,0.45,0.55,500,\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("\"my encoder\",easy-zsl"), std::string::npos) << csv;  // neither ours nor the paper's
}

TEST(Report, PaperCellsAreTheSeedPapersTableOne) {
  double v = 0;
  ASSERT_TRUE(paper_cell("beta-DRAW, beta = 100", "easy-zsl", &v));
  EXPECT_DOUBLE_EQ(v, 0.82);
  ASSERT_TRUE(paper_cell("beta-DRAW, beta = 1", "medium-zsl", &v));
  EXPECT_DOUBLE_EQ(v, 0.13);
  EXPECT_FALSE(paper_cell("A3C-GA", "hard-mt", &v));
  // A variant of a paper row is compared with that row.
  ASSERT_TRUE(paper_cell("A3C-GA, bf16, seed 2", "medium-mt", &v));
  EXPECT_DOUBLE_EQ(v, 0.89);
  ASSERT_TRUE(paper_cell("beta-DRAW, beta = 1 (25 epochs)", "easy-mt", &v));
  EXPECT_DOUBLE_EQ(v, 0.76);
  ASSERT_TRUE(paper_cell("beta-DRAW, beta = 100", "easy-zsl", &v));  // not beta = 1's
  EXPECT_DOUBLE_EQ(v, 0.82);
  EXPECT_FALSE(paper_cell("A3C-GA2", "easy-mt", &v));
  EXPECT_FALSE(paper_cell("beta-DRAW, beta = 10", "easy-mt", &v));
  EXPECT_FALSE(paper_cell("VAE, beta = 1", "easy-mt", &v));
}

TEST(Report, TwoRunsFillingOneCellAreRefusedByName) {
  testing::TempDir tmp;
  const std::string a = make_run(tmp.path, "seed1", "A3C-GA", "easy");
  const std::string b = make_run(tmp.path, "seed2", "A3C-GA", "easy");
  add_eval(a, "easy-mt", 0.98, 0.96, 0.99);
  add_eval(b, "easy-mt", 0.82, 0.79, 0.85);
  const std::string m = error_of({a, b});
  EXPECT_NE(m.find(a), std::string::npos) << m;
  EXPECT_NE(m.find(b), std::string::npos) << m;
  EXPECT_NE(m.find("easy-mt"), std::string::npos) << m;
  EXPECT_NE(m.find("'A3C-GA'"), std::string::npos) << m;
  // The same runs without a shared cell are one row.
  std::filesystem::remove(b + "/eval-easy-mt.json");
  add_eval(b, "easy-zsl", 0.82, 0.78, 0.85);
  EXPECT_EQ(error_of({a, b}), "");
}

TEST(Report, UnreadableRunsAreNamedWithWhatIsWrong) {
  testing::TempDir tmp;
  const std::string missing = tmp.path + "/no-such-run";
  EXPECT_NE(error_of({missing}).find(missing + "/run.json"), std::string::npos) << error_of({missing});

  const std::string bad_json = make_run(tmp.path, "bad-json", "x", "easy");
  write(bad_json + "/run.json", "{\"label\": ");
  EXPECT_NE(error_of({bad_json}).find("is not valid JSON"), std::string::npos) << error_of({bad_json});

  const std::string no_label = make_run(tmp.path, "no-label", "x", "easy");
  write(no_label + "/run.json", R"({"difficulty": "easy"})");
  const std::string m = error_of({no_label});
  EXPECT_NE(m.find(no_label + "/run.json"), std::string::npos) << m;
  EXPECT_NE(m.find("\"label\""), std::string::npos) << m;

  const std::string bad_eval = make_run(tmp.path, "bad-eval", "x", "easy");
  write(bad_eval + "/eval-easy-zsl.json", R"({"accuracy": 0.5, "episodes": 500})");
  const std::string e = error_of({bad_eval});
  EXPECT_NE(e.find(bad_eval + "/eval-easy-zsl.json"), std::string::npos) << e;
  EXPECT_NE(e.find("ci95"), std::string::npos) << e;
}

// Only the run's own numbers fill its row: an Easy run's Medium result (a transfer evaluation)
// or a result on another scenario is left out with a note, a file whose contents are not its
// name's is refused, and a result of an earlier checkpoint is noted.
TEST(Report, CellsAreTheRunsOwnResults) {
  testing::TempDir tmp;
  const std::string easy = make_run(tmp.path, "easy", "A3C-GA", "easy");
  write(easy + "/run.json", R"({"label": "A3C-GA", "difficulty": "easy", "scenario": "benchmark"})");
  add_eval(easy, "easy-mt", 0.9, 0.87, 0.92);
  add_eval(easy, "medium-mt", 0.4, 0.36, 0.44);
  write(easy + "/eval-easy-zsl.json",
        R"({"accuracy": 0.5, "ci95": [0.4, 0.6], "episodes": 500, "difficulty": "easy", "split": "test",
            "scenario": "my-rooms"})");
  std::vector<std::string> notes;
  auto rows = collect_table({easy}, &notes);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].cells.count("medium-mt"), 0u);
  EXPECT_EQ(rows[0].cells.count("easy-zsl"), 0u);
  EXPECT_DOUBLE_EQ(rows[0].cells.at("easy-mt").accuracy, 0.9);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find(easy + "/eval-easy-zsl.json' left out"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("my-rooms"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find(easy + "/eval-medium-mt.json' left out"), std::string::npos) << notes[1];
  EXPECT_NE(notes[1].find("transfer"), std::string::npos) << notes[1];

  // A medium ZSL result under the easy MT name.
  write(easy + "/eval-easy-mt.json",
        R"({"accuracy": 0.5, "ci95": [0.4, 0.6], "episodes": 500, "difficulty": "medium", "split": "test"})");
  const std::string m = error_of({easy});
  EXPECT_NE(m.find(easy + "/eval-easy-mt.json' holds a medium --split test result"), std::string::npos) << m;

  // A result of another checkpoint than the run's policy.pt stays in the table, noted.
  write(easy + "/policy.pt", "weights");
  write(easy + "/eval-easy-mt.json",
        R"({"accuracy": 0.9, "ci95": [0.87, 0.92], "episodes": 500, "difficulty": "easy", "split": "train",
            "scenario": "benchmark", "policy_fingerprint": "0123456789abcdef", "policy_env_steps": 832000})");
  std::filesystem::remove(easy + "/eval-medium-mt.json");
  std::filesystem::remove(easy + "/eval-easy-zsl.json");
  notes.clear();
  rows = collect_table({easy}, &notes);
  EXPECT_DOUBLE_EQ(rows[0].cells.at("easy-mt").accuracy, 0.9);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("earlier checkpoint (832000 env steps)"), std::string::npos) << notes[0];
  // The same file evaluated: no note.
  write(easy + "/eval-easy-mt.json",
        R"({"accuracy": 0.9, "ci95": [0.87, 0.92], "episodes": 500, "policy_fingerprint": ")" +
            file_fingerprint(easy + "/policy.pt") + R"("})");
  notes.clear();
  collect_table({easy}, &notes);
  EXPECT_TRUE(notes.empty()) << notes[0];

  // One run given twice.
  const std::string twice = error_of({easy, easy + "/"});
  EXPECT_NE(twice.find("is given twice"), std::string::npos) << twice;
}

TEST(Report, LabelsAreEscapedAndSmallSamplesShowTheirSize) {
  testing::TempDir tmp;
  const std::string run = make_run(tmp.path, "r", "x", "easy");
  write(run + "/run.json", R"({"label": "beta \"v2\" | big\nrun", "difficulty": "easy"})");
  write(run + "/eval-easy-mt.json", R"({"accuracy": 0.5, "ci95": [0.4, 0.6], "episodes": 120})");
  const auto rows = collect_table({run});
  const std::string md = table_markdown(rows);
  EXPECT_NE(md.find("| beta \"v2\" \\| big run | 0.50 [0.40, 0.60] (n = 120) | - | - | - |"), std::string::npos) << md;
  const std::string csv = table_csv(rows);
  EXPECT_NE(csv.find("\"beta \"\"v2\"\" | big\nrun\",easy-mt,0.5,0.4,0.6,120,\n"), std::string::npos) << csv;
}

TEST(Report, LearningCurvesAreOnePngPerDifficulty) {
  testing::TempDir tmp;
  const std::string a = make_run(tmp.path, "a", "run a", "easy");
  const std::string b = make_run(tmp.path, "b", "run b", "easy");
  const std::string c = make_run(tmp.path, "c", "run c", "medium");
  const std::string out = tmp.path + "/out";
  std::filesystem::create_directories(out);
  const auto files = plot_learning_curves({a, b, c}, out);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], out + "/figure5-easy.png");
  EXPECT_EQ(files[1], out + "/figure5-medium.png");
  for (const std::string& f : files) {
    const cv::Mat img = cv::imread(f);
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_EQ(img.cols, 1000);
    // Curves are drawn in colour on a white, black-lined figure.
    bool coloured = false;
    for (int y = 0; y < img.rows && !coloured; ++y)
      for (int x = 0; x < img.cols && !coloured; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        coloured = std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 60;
      }
    EXPECT_TRUE(coloured) << f;
  }
  // A run without a difficulty cannot be placed on a figure.
  write(c + "/run.json", R"({"label": "run c"})");
  try {
    plot_learning_curves({c}, out);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("\"difficulty\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace langground::trainer
