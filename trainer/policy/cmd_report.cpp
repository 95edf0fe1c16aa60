#include <cstdio>
#include <sstream>

#include "trainer/cli_args.h"
#include "server/sim/atomic_file.h"
#include "trainer/commands.h"
#include "trainer/output_dir.h"
#include "trainer/policy/report.h"

namespace langground::trainer {

int cmd_report(int argc, char** argv) {
  ArgParser args("report",
                 "Table 1 (Markdown + CSV, the paper's numbers beside ours) and Figure 5 (accuracy against "
                 "env steps and wall time, one PNG per difficulty) from run directories.");
  args.required("runs", "DIR,DIR,...", "train-policy run directories (with eval-*.json files)")
      .flag("out", "DIR", "where table1.md, table1.csv and figure5-*.png go", "report");
  if (!args.parse(argc, argv)) return 0;
  std::vector<std::string> runs;
  std::istringstream list(args.str("runs"));
  for (std::string d; std::getline(list, d, ',');)
    if (!d.empty()) runs.push_back(d);
  if (runs.empty()) throw UsageError("--runs: no run directories given");
  const std::string out = args.str("out");
  ensure_output_dir(out, "report");
  std::vector<std::string> notes;
  auto rows = collect_table(runs, &notes);
  std::string md = table_markdown(rows);
  if (!notes.empty()) {
    md += "\nNotes:\n";
    for (const std::string& n : notes) md += "- " + n + "\n";
  }
  sim::write_file_atomically(out + "/table1.md", md);
  sim::write_file_atomically(out + "/table1.csv", table_csv(rows));
  std::printf("%s\n", md.c_str());
  for (const std::string& f : plot_learning_curves(runs, out)) std::printf("written %s\n", f.c_str());
  std::printf("written %s/table1.md, %s/table1.csv\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace langground::trainer
