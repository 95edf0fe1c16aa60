// Table 1 and Figure 5 from this project's own runs (torch-free). A run directory holds run.json
// (label, encoder, difficulty), train_log.csv and eval-<difficulty>-<mt|zsl>.json files.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace langground::trainer {

struct Cell {
  bool present = false;
  double accuracy = 0, low = 0, high = 0;
  int episodes = 0;
};

struct TableRow {
  std::string label;
  std::map<std::string, Cell> cells;  // "easy-mt", "easy-zsl", "medium-mt", "medium-zsl"
};

// Rows merged by label across runs (a label's Easy and Medium runs share one row), in the order
// of the paper's table for known labels, then the rest by name.
std::vector<TableRow> collect_table(const std::vector<std::string>& run_dirs);
// The seed paper's Table 1 numbers for a label, if it has them (e.g. "A3C-GA", "beta-DRAW, beta = 20").
bool paper_cell(const std::string& label, const std::string& column, double* value);

std::string table_markdown(const std::vector<TableRow>& rows);
std::string table_csv(const std::vector<TableRow>& rows);

// Figure 5: train accuracy against env steps and against wall time, one PNG per difficulty
// (out_dir/figure5-<difficulty>.png). Returns the files written.
std::vector<std::string> plot_learning_curves(const std::vector<std::string>& run_dirs, const std::string& out_dir);

}  // namespace langground::trainer
