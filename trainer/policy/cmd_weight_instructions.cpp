#include <cstdio>
#include <filesystem>

#include "server/sim/atomic_file.h"
#include "trainer/cli_args.h"
#include "trainer/commands.h"
#include "trainer/output_dir.h"
#include "trainer/policy/instruction_weights.h"

namespace langground::trainer {

int cmd_weight_instructions(int argc, char** argv) {
  ArgParser args("weight-instructions",
                 "A curriculum scenario: the train instructions repeated by a policy's error rate in an MT "
                 "evaluation (1 + round(--scale x error) copies each, at most --max-copies), for train-policy "
                 "--scenario-dir DIR --scenario NAME. Its words are the scenario's, so a policy warm-starts on it "
                 "(--init-policy) and is still evaluated on the scenario itself.");
  args.required("eval", "FILE", "an eval --split train result (JSON) of the policy to weight for")
      .required("out", "DIR/NAME.json", "the scenario file to write; NAME is its scenario's name")
      .flag("scenario-file", "FILE", "the scenario to weight (default: the benchmark)", "")
      .flag("scale", "K", "copies per unit of error rate", "10")
      .flag("max-copies", "N", "the most copies of one instruction", "5");
  if (!args.parse(argc, argv)) return 0;
  const std::filesystem::path out(args.str("out"));
  const std::string name = out.stem().string();
  if (out.extension() != ".json" || name.empty())
    throw UsageError("--out " + out.string() + ": expected DIR/NAME.json");
  if (name == "benchmark") throw UsageError("--out " + out.string() + ": the name 'benchmark' is the built-in's");
  const std::string base_file = args.str("scenario-file");
  const sim::Scenario base = base_file.empty() ? sim::benchmark_scenario() : sim::load_scenario_file(base_file);
  const TrainEvaluation eval = read_train_evaluation(args.str("eval"));
  if (eval.scenario != base.name)
    throw std::runtime_error("the evaluation '" + args.str("eval") + "' ran on the scenario '" + eval.scenario +
                             "', not on '" + base.name + "' (--scenario-file)");
  const std::vector<int> copies =
      instruction_copies(base.train, eval.per_instruction, args.number("scale"), args.int32("max-copies"));
  sim::Scenario weighted = weighted_scenario(base, copies, name);
  weighted.description = "'" + base.name + "' with its train instructions repeated by the error rates of " +
                         args.str("eval") + " (1 + round(" + args.str("scale") + " x error), at most " +
                         args.str("max-copies") + " copies)";
  sim::validate_scenario(weighted);
  ensure_output_file_dir(out.string(), "scenario");
  sim::write_file_atomically(out.string(), sim::scenario_to_json(weighted));
  for (size_t i = 0; i < copies.size(); ++i)
    if (copies[i] > 1) {
      const InstructionTally& t = eval.per_instruction.at(base.train[i].text);
      std::printf("%d x %-34s %d of %d right\n", copies[i], base.train[i].text.c_str(), t.successes, t.episodes);
    }
  std::printf("written %s: scenario '%s', %zu train instructions (%zu in '%s')\n", out.string().c_str(),
              name.c_str(), weighted.train.size(), base.train.size(), base.name.c_str());
  return 0;
}

}  // namespace langground::trainer
