#include "trainer/policy/report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "trainer/policy/json_file.h"
#include "trainer/policy/run_record.h"
#include "trainer/policy/train_log.h"

namespace langground::trainer {

using nlohmann::json;

namespace {

const char* const kColumns[] = {"easy-mt", "easy-zsl", "medium-mt", "medium-zsl"};

struct PaperRow {
  const char* label;
  double easy_mt, easy_zsl, medium_mt, medium_zsl;
};
// Seed paper, Table 1.
const PaperRow kPaper[] = {
    {"A3C-GA", 1.00, 0.81, 0.89, 0.75},
    {"beta-DRAW, beta = 1", 0.76, 0.43, 0.25, 0.13},
    {"beta-DRAW, beta = 20", 1.00, 0.75, 0.90, 0.77},
    {"beta-DRAW, beta = 50", 1.00, 0.78, 0.86, 0.70},
    {"beta-DRAW, beta = 100", 1.00, 0.82, 0.88, 0.75},
};

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

// The paper's row a label names: the row's own label, or it followed by a variant after ", " or
// " (" ("A3C-GA, bf16, seed 2", "beta-DRAW, beta = 1 (25 epochs)"; not "beta-DRAW, beta = 100"
// for beta = 1). -1 when none.
int paper_row(const std::string& label) {
  for (size_t i = 0; i < std::size(kPaper); ++i) {
    const std::string row = kPaper[i].label;
    if (label.compare(0, row.size(), row) != 0) continue;
    const std::string rest = label.substr(row.size());
    if (rest.empty() || rest.rfind(", ", 0) == 0 || rest.rfind(" (", 0) == 0) return static_cast<int>(i);
  }
  return -1;
}

int paper_rank(const std::string& label) {
  const int row = paper_row(label);
  return row < 0 ? 100 : row;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

struct Curve {
  std::string label;
  std::vector<double> steps, wall, accuracy;
};

Curve read_curve(const std::string& dir, const std::string& label) {
  Curve c{label, {}, {}, {}};
  for (const TrainLogRow& r : read_train_log(dir + "/train_log.csv")) {
    c.wall.push_back(r.wall_s);
    c.steps.push_back(static_cast<double>(r.env_steps));
    c.accuracy.push_back(r.train_accuracy);
  }
  return c;
}

// Twelve distinguishable line colors (BGR), so a Table 1 worth of runs never shares one.
cv::Scalar curve_color(size_t i) {
  static const cv::Scalar kColors[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},
                                       {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127},
                                       {34, 189, 188}, {207, 190, 23}, {0, 0, 0},       {128, 0, 0}};
  return kColors[i % std::size(kColors)];
}

constexpr int kPanelHeight = 340, kLegendRow = 18;

// One panel: each curve's accuracy against x (steps or wall seconds).
void draw_panel(cv::Mat& img, cv::Rect area, const std::vector<Curve>& curves, bool by_wall, const std::string& xlabel) {
  double xmax = 1;
  for (const Curve& c : curves)
    for (double x : by_wall ? c.wall : c.steps) xmax = std::max(xmax, x);
  const cv::Rect plot(area.x + 50, area.y + 20, area.width - 70, area.height - 60);
  cv::rectangle(img, plot, {0, 0, 0}, 1);
  for (int k = 0; k <= 4; ++k) {
    const int y = plot.y + plot.height - k * plot.height / 4;
    cv::line(img, {plot.x, y}, {plot.x + plot.width, y}, {225, 225, 225}, 1);
    cv::putText(img, fmt(k / 4.0), {area.x + 8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  char xmax_text[32];
  std::snprintf(xmax_text, sizeof xmax_text, by_wall ? "%.0f s" : "%.3g", xmax);
  cv::putText(img, xmax_text, {plot.x + plot.width - 60, plot.y + plot.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "0", {plot.x, plot.y + plot.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, xlabel, {plot.x + plot.width / 2 - 60, plot.y + plot.height + 34}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  for (size_t i = 0; i < curves.size(); ++i) {
    const Curve& c = curves[i];
    const auto& xs = by_wall ? c.wall : c.steps;
    std::vector<cv::Point> pts;
    for (size_t k = 0; k < xs.size(); ++k)
      pts.push_back({plot.x + static_cast<int>(xs[k] / xmax * plot.width),
                     plot.y + plot.height - static_cast<int>(std::clamp(c.accuracy[k], 0.0, 1.0) * plot.height)});
    if (pts.size() > 1) cv::polylines(img, pts, false, curve_color(i), 2, cv::LINE_AA);
  }
}

// The legend under both panels, two columns, a line sample beside each label.
void draw_legend(cv::Mat& img, int top, const std::vector<Curve>& curves) {
  for (size_t i = 0; i < curves.size(); ++i) {
    const int x = 60 + 470 * static_cast<int>(i % 2), y = top + kLegendRow * static_cast<int>(i / 2) + 12;
    cv::line(img, {x, y - 4}, {x + 28, y - 4}, curve_color(i), 2, cv::LINE_AA);
    cv::putText(img, curves[i].label, {x + 36, y}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  }
}

// A string field of a run's run.json (`run`, read from `dir`); a missing one names the file.
std::string run_field(const json& run, const std::string& dir, const char* key) {
  if (!run.contains(key) || !run.at(key).is_string())
    throw std::runtime_error("'" + dir + "/run.json' has no \"" + key + "\" string");
  return run.at(key).get<std::string>();
}

// One eval-*.json file as a table cell. A missing or mistyped field names the file.
Cell read_cell(const std::string& path, const json& e) {
  try {
    Cell cell;
    cell.present = true;
    cell.accuracy = e.at("accuracy").get<double>();
    cell.low = e.at("ci95").at(0).get<double>();
    cell.high = e.at("ci95").at(1).get<double>();
    cell.episodes = e.at("episodes").get<int>();
    return cell;
  } catch (const json::exception& ex) {
    throw std::runtime_error("'" + path + "' is not an eval result (accuracy, ci95, episodes): " + ex.what());
  }
}

// Labels are free text (--label): a '|' or a line break would end a Markdown cell, a '"' a CSV field.
std::string markdown_cell_text(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|') out += "\\|";
    else out += (ch == '\n' || ch == '\r') ? ' ' : ch;
  }
  return out;
}

std::string csv_quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

// A string field of an eval result, "" when an older eval did not record it.
std::string recorded(const json& e, const char* key) {
  return e.contains(key) && e.at(key).is_string() ? e.at(key).get<std::string>() : "";
}

}  // namespace

bool paper_cell(const std::string& label, const std::string& column, double* value) {
  const int row = paper_row(label);
  if (row < 0) return false;
  const PaperRow& p = kPaper[row];
  const double v[] = {p.easy_mt, p.easy_zsl, p.medium_mt, p.medium_zsl};
  for (size_t i = 0; i < std::size(kColumns); ++i)
    if (column == kColumns[i]) {
      *value = v[i];
      return true;
    }
  return false;
}

std::vector<TableRow> collect_table(const std::vector<std::string>& run_dirs, std::vector<std::string>* notes) {
  auto note = [&](const std::string& text) {
    if (notes) notes->push_back(text);
  };
  std::map<std::string, TableRow> rows;
  std::map<std::pair<std::string, std::string>, std::string> source;  // (label, column) -> run dir
  std::map<std::string, std::string> given;                           // canonical path -> as given
  for (const std::string& dir : run_dirs) {
    auto [seen, first] = given.emplace(std::filesystem::weakly_canonical(dir).string(), dir);
    if (!first) throw std::runtime_error("run '" + dir + "' is given twice (also as '" + seen->second + "')");
    const json run = read_json_file(dir + "/run.json");
    const std::string label = run_field(run, dir, "label");
    const std::string run_difficulty = recorded(run, "difficulty"), run_scenario = recorded(run, "scenario");
    const std::string policy = dir + "/policy.pt";
    const std::string policy_now = file_exists(policy) ? file_fingerprint(policy) : "";
    TableRow& row = rows[label];
    row.label = label;
    for (const char* column : kColumns) {
      const std::string path = dir + "/eval-" + column + ".json";
      if (!file_exists(path)) continue;
      const json e = read_json_file(path);
      const std::string col = column, difficulty = col.substr(0, col.find('-'));
      const std::string split = col.substr(col.find('-') + 1) == "mt" ? "train" : "test";
      if (!recorded(e, "difficulty").empty() &&
          (recorded(e, "difficulty") != difficulty || recorded(e, "split") != split))
        throw std::runtime_error("'" + path + "' holds a " + recorded(e, "difficulty") + " --split " +
                                 recorded(e, "split") + " result, not " + difficulty + " --split " + split +
                                 " as its name says: rename it or evaluate again");
      if (!run_difficulty.empty() && run_difficulty != difficulty) {
        note("'" + path + "' left out: the run trained on " + run_difficulty + ", so its " + difficulty +
             " result is a transfer evaluation, not this table's");
        continue;
      }
      if (!recorded(e, "scenario").empty() && !run_scenario.empty() && recorded(e, "scenario") != run_scenario) {
        note("'" + path + "' left out: it evaluates the scenario '" + recorded(e, "scenario") +
             "', the run trained on '" + run_scenario + "'");
        continue;
      }
      // Two runs filling one cell would leave only the later one's number in the table.
      auto [it, fresh] = source.emplace(std::make_pair(label, col), dir);
      if (!fresh)
        throw std::runtime_error("runs '" + it->second + "' and '" + dir + "' both have a " + column +
                                 " result under the label '" + label +
                                 "': one cell per label, so give one of them another \"label\" in its run.json "
                                 "or leave it out of --runs");
      row.cells[column] = read_cell(path, e);
      const std::string evaluated = recorded(e, "policy_fingerprint");
      if (!evaluated.empty() && !policy_now.empty() && evaluated != policy_now)
        note("'" + path + "' evaluates an earlier checkpoint (" +
             (e.contains("policy_env_steps") ? e.at("policy_env_steps").dump() : std::string("?")) +
             " env steps) than '" + policy + "' holds now");
    }
  }
  std::vector<TableRow> out;
  for (auto& [label, row] : rows) out.push_back(row);
  std::stable_sort(out.begin(), out.end(), [](const TableRow& a, const TableRow& b) {
    return paper_rank(a.label) != paper_rank(b.label) ? paper_rank(a.label) < paper_rank(b.label) : a.label < b.label;
  });
  return out;
}

std::string table_markdown(const std::vector<TableRow>& rows) {
  std::ostringstream m;
  m << "| Model | Easy MT | Easy ZSL | Medium MT | Medium ZSL |\n|---|---|---|---|---|\n";
  for (const TableRow& r : rows) {
    m << "| " << markdown_cell_text(r.label);
    for (const char* column : kColumns) {
      m << " | ";
      auto it = r.cells.find(column);
      if (it != r.cells.end() && it->second.present)
        m << fmt(it->second.accuracy) << " [" << fmt(it->second.low) << ", " << fmt(it->second.high) << "]"
          << (it->second.episodes < 500 ? " (n = " + std::to_string(it->second.episodes) + ")" : "");
      else
        m << "-";
      double p;
      if (paper_cell(r.label, column, &p)) m << " (paper " << fmt(p) << ")";
    }
    m << " |\n";
  }
  m << "\nAccuracy = fraction of greedy episodes that reach the correct object, with its 95% Wilson interval; "
       "(paper x) = the seed paper's Table 1.\n";
  return m.str();
}

std::string table_csv(const std::vector<TableRow>& rows) {
  std::ostringstream m;
  m << "model,column,accuracy,ci_low,ci_high,episodes,paper\n";
  for (const TableRow& r : rows)
    for (const char* column : kColumns) {
      auto it = r.cells.find(column);
      double p = 0;
      const bool has_paper = paper_cell(r.label, column, &p);
      if ((it == r.cells.end() || !it->second.present) && !has_paper) continue;
      m << csv_quoted(r.label) << "," << column << ",";
      if (it != r.cells.end() && it->second.present)
        m << it->second.accuracy << "," << it->second.low << "," << it->second.high << "," << it->second.episodes;
      else
        m << ",,,";
      m << "," << (has_paper ? fmt(p) : "") << "\n";
    }
  return m.str();
}

std::vector<std::string> plot_learning_curves(const std::vector<std::string>& run_dirs, const std::string& out_dir) {
  std::map<std::string, std::vector<Curve>> by_difficulty;
  for (const std::string& dir : run_dirs) {
    const json run = read_json_file(dir + "/run.json");
    by_difficulty[run_field(run, dir, "difficulty")].push_back(read_curve(dir, run_field(run, dir, "label")));
  }
  std::vector<std::string> written;
  for (const auto& [difficulty, curves] : by_difficulty) {
    const int legend_rows = static_cast<int>((curves.size() + 1) / 2);
    cv::Mat img(20 + kPanelHeight + legend_rows * kLegendRow + 8, 1000, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(img, "Train accuracy (last 200 episodes), " + difficulty, {20, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    draw_panel(img, {0, 20, 500, kPanelHeight}, curves, false, "env steps");
    draw_panel(img, {500, 20, 500, kPanelHeight}, curves, true, "wall time");
    draw_legend(img, 20 + kPanelHeight, curves);
    const std::string path = out_dir + "/figure5-" + difficulty + ".png";
    if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write '" + path + "'");
    written.push_back(path);
  }
  return written;
}

}  // namespace langground::trainer
