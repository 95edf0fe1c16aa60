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
// of the paper's table for its rows and their variants (see paper_cell), then the rest by name.
// Two runs that fill one cell of a label, or one run given twice, are refused, naming both; so is
// an eval file that records another difficulty or split than its name's. Results that are not
// the run's own Table 1 numbers are left out with a note in `notes` (may be null): another
// difficulty than the run trained on (a transfer evaluation) or another scenario. A result of an
// earlier checkpoint than the run's policy.pt stays in, with a note.
std::vector<TableRow> collect_table(const std::vector<std::string>& run_dirs,
                                    std::vector<std::string>* notes = nullptr);
// The seed paper's Table 1 number for a label's cell, if it has one: the label is a paper row's
// ("A3C-GA", "beta-DRAW, beta = 20") or one of its variants ("A3C-GA, seed 2", "beta-DRAW, beta = 1
// (25 epochs)"), whose rows follow the paper's in the table.
bool paper_cell(const std::string& label, const std::string& column, double* value);

// Cells of fewer than 500 episodes (the benchmark's minimum for a reported number) show their count.
std::string table_markdown(const std::vector<TableRow>& rows);
std::string table_csv(const std::vector<TableRow>& rows);

// Figure 5: train accuracy against env steps and against wall time, one PNG per difficulty
// (out_dir/figure5-<difficulty>.png). Returns the files written.
std::vector<std::string> plot_learning_curves(const std::vector<std::string>& run_dirs, const std::string& out_dir);

}  // namespace langground::trainer
