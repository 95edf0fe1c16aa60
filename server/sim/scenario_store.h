// The scenarios a server offers, by name and version, optionally persisted in a directory (one
// JSON file per scenario, written atomically). The built-in "benchmark" scenario is always present
// and read-only, so the paper's numbers stay reproducible. Thread-safe.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "server/sim/atomic_file.h"
#include "server/sim/scenario.h"

namespace langground::sim {

struct ScenarioSummary {
  std::string name;
  int version = 0;
  bool read_only = false;
  std::string summary;  // e.g. "18 classes, 55 train / 15 test instructions, 30 steps"
};

// Errors a caller can map to protocol error codes.
struct ScenarioNotFound : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct ScenarioReadOnly : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct ScenarioExists : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Validation failures are std::invalid_argument listing every offending field and value.

class ScenarioStore {
 public:
  static constexpr const char* kBuiltinName = "benchmark";

  // `dir` empty: in memory only. Otherwise every *.json file in it is loaded (created if absent);
  // files that fail to load are reported in load_errors() and left untouched on disk (their names
  // stay taken until the file is mended and the server restarted).
  explicit ScenarioStore(std::string dir = "");

  std::vector<ScenarioSummary> list() const;
  std::shared_ptr<const Scenario> get(const std::string& name) const;  // throws ScenarioNotFound
  std::string get_json(const std::string& name) const;

  // A new scenario as a copy of `from` (version 1, or past the last version of a deleted scenario
  // of that name). Throws ScenarioExists / ScenarioNotFound.
  std::shared_ptr<const Scenario> create_copy(const std::string& name, const std::string& from);
  // Create or replace a scenario from a complete JSON document; its name is taken from the
  // document. Replacing bumps the version past the stored one.
  std::shared_ptr<const Scenario> apply_json(const std::string& json_text);
  // Edit fields by dotted path, e.g. {"max_steps", "20"}, {"rewards.wrong", "-0.5"},
  // {"layouts.medium.x_range", "[200, 330]"}, {"classes[3].radius", "18"}; values are JSON
  // (a bare word is taken as a string). All edits are validated together; on any error nothing
  // changes. Returns the new version.
  std::shared_ptr<const Scenario> set_fields(const std::string& name,
                                             const std::vector<std::pair<std::string, std::string>>& edits);
  // What set_fields would commit (edits applied, version bumped), neither validated nor stored:
  // lets a caller collect further problems (e.g. art missing from a WAD) with the validation's.
  // Throws what set_fields throws for unknown names, paths and types.
  Scenario preview_fields(const std::string& name,
                          const std::vector<std::pair<std::string, std::string>>& edits) const;
  void remove(const std::string& name);  // throws ScenarioNotFound / ScenarioReadOnly

  const std::vector<std::string>& load_errors() const { return load_errors_; }
  const std::string& dir() const { return dir_; }

 private:
  std::shared_ptr<const Scenario> commit(Scenario s);  // caller holds mu_
  Scenario edited(const std::string& name,
                  const std::vector<std::pair<std::string, std::string>>& edits) const;  // holds mu_
  void persist(const Scenario& s) const;
  std::string path_for(const std::string& name) const;
  void check_writable(const std::string& name) const;
  void check_free(const std::string& name) const;  // refuses a name whose file failed to load

  std::string dir_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<const Scenario>> scenarios_;
  // Names whose file in dir_ failed to load: taken, so a create or apply cannot overwrite the file.
  std::map<std::string, std::string> unloadable_;  // name -> its load error
  // The last version each name had, kept past a delete: a name made again continues from it, so
  // an env still on the deleted scenario does not take the new one for its next version.
  std::map<std::string, int> last_version_;
  std::vector<std::string> load_errors_;
};

// Scenario names are file names too: 1-64 chars of [A-Za-z0-9_-]. Throws invalid_argument.
void check_scenario_name(const std::string& name);

}  // namespace langground::sim
