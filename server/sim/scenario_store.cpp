#include "server/sim/scenario_store.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace langground::sim {

using nlohmann::json;

namespace {

std::string summarize(const Scenario& s) {
  std::ostringstream m;
  m << s.classes.size() << " classes, " << s.train.size() << " train / " << s.test.size()
    << " test instructions, " << s.max_steps << " steps of " << s.tics_per_action << " tics";
  if (!s.description.empty()) m << "; " << s.description;
  return m.str();
}

std::string errno_text() { return std::strerror(errno); }

// Resolves "a.b[2].c" inside `root`, creating nothing: every step must exist.
json& resolve(json& root, const std::string& path) {
  json* node = &root;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') { ++i; continue; }
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos) throw std::invalid_argument(path + ": unclosed '['");
      const std::string idx = path.substr(i + 1, close - i - 1);
      if (!node->is_array()) throw std::invalid_argument(path + ": '" + path.substr(0, i) + "' is not a list");
      size_t k = 0;
      try {
        k = std::stoul(idx);
      } catch (...) {
        throw std::invalid_argument(path + ": index '" + idx + "' is not a number");
      }
      if (k >= node->size())
        throw std::invalid_argument(path + ": index " + idx + " out of range (" + std::to_string(node->size()) + " entries)");
      node = &(*node)[k];
      i = close + 1;
      continue;
    }
    const size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (!node->is_object() || !node->contains(key))
      throw std::invalid_argument(path + ": no field '" + key + "'");
    node = &(*node)[key];
    i = end == std::string::npos ? path.size() : end;
  }
  return *node;
}

}  // namespace

void check_scenario_name(const std::string& name) {
  bool ok = !name.empty() && name.size() <= 64;
  for (char c : name) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  if (!ok)
    throw std::invalid_argument("scenario name '" + name + "': must be 1-64 characters of A-Z a-z 0-9 _ -");
}

ScenarioStore::ScenarioStore(std::string dir) : dir_(std::move(dir)) {
  scenarios_[kBuiltinName] = std::make_shared<const Scenario>(benchmark_scenario());
  if (dir_.empty()) return;
  if (::mkdir(dir_.c_str(), 0755) != 0 && errno != EEXIST)
    throw std::runtime_error("cannot create scenario directory '" + dir_ + "': " + errno_text());
  DIR* d = ::opendir(dir_.c_str());
  if (!d) throw std::runtime_error("cannot read scenario directory '" + dir_ + "': " + errno_text());
  std::vector<std::string> files;
  while (dirent* e = ::readdir(d)) {
    const std::string f = e->d_name;
    if (f.size() > 5 && f.compare(f.size() - 5, 5, ".json") == 0) files.push_back(f);
  }
  ::closedir(d);
  for (const std::string& f : files) {
    const std::string path = dir_ + "/" + f;
    try {
      Scenario s = load_scenario_file(path);
      if (s.name == kBuiltinName) throw std::runtime_error("the name 'benchmark' is reserved for the built-in scenario");
      if (path_for(s.name) != path)
        throw std::runtime_error("file name does not match the scenario name '" + s.name + "'");
      const std::string name = s.name;  // (the right side of = is evaluated first in C++17)
      last_version_[name] = s.version;
      scenarios_[name] = std::make_shared<const Scenario>(std::move(s));
    } catch (const std::exception& e) {
      load_errors_.push_back(path + ": " + e.what());
      unloadable_[f.substr(0, f.size() - 5)] = e.what();
    }
  }
}

std::string ScenarioStore::path_for(const std::string& name) const { return dir_ + "/" + name + ".json"; }

std::vector<ScenarioSummary> ScenarioStore::list() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<ScenarioSummary> out;
  for (const auto& [name, s] : scenarios_)
    out.push_back({name, s->version, name == kBuiltinName, summarize(*s)});
  return out;
}

std::shared_ptr<const Scenario> ScenarioStore::get(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = scenarios_.find(name);
  if (it == scenarios_.end()) throw ScenarioNotFound("no scenario named '" + name + "'");
  return it->second;
}

std::string ScenarioStore::get_json(const std::string& name) const { return scenario_to_json(*get(name)); }

void ScenarioStore::check_writable(const std::string& name) const {
  if (name == kBuiltinName)
    throw ScenarioReadOnly("scenario 'benchmark' is the built-in benchmark and read-only; copy it "
                           "(create NAME --from benchmark) and edit the copy");
}

void ScenarioStore::persist(const Scenario& s) const {
  if (!dir_.empty()) write_file_atomically(path_for(s.name), scenario_to_json(s) + "\n");
}

void ScenarioStore::check_free(const std::string& name) const {
  if (auto bad = unloadable_.find(name); bad != unloadable_.end())
    throw ScenarioExists("scenario '" + name + "': its file " + path_for(name) +
                         " failed to load when the server started (" + bad->second +
                         "); mend or remove the file and restart the server, or choose another name");
}

std::shared_ptr<const Scenario> ScenarioStore::commit(Scenario s) {
  check_scenario_name(s.name);  // the name becomes a file name
  validate_scenario(s);
  persist(s);  // disk first: if it fails, memory is unchanged too
  auto ptr = std::make_shared<const Scenario>(std::move(s));
  scenarios_[ptr->name] = ptr;
  last_version_[ptr->name] = ptr->version;
  return ptr;
}

std::shared_ptr<const Scenario> ScenarioStore::create_copy(const std::string& name, const std::string& from) {
  check_scenario_name(name);
  std::lock_guard<std::mutex> lock(mu_);
  if (scenarios_.count(name)) throw ScenarioExists("scenario '" + name + "' already exists");
  check_free(name);
  auto it = scenarios_.find(from);
  if (it == scenarios_.end()) throw ScenarioNotFound("no scenario named '" + from + "' to copy from");
  Scenario s = *it->second;
  s.name = name;
  auto last = last_version_.find(name);
  s.version = last == last_version_.end() ? 1 : last->second + 1;
  if (s.description.empty() || from == kBuiltinName) s.description = "copy of " + from;
  return commit(std::move(s));
}

std::shared_ptr<const Scenario> ScenarioStore::apply_json(const std::string& json_text) {
  Scenario s;
  try {
    s = parse_scenario_json(json_text, "scenario document");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  check_scenario_name(s.name);
  check_writable(s.name);
  std::lock_guard<std::mutex> lock(mu_);
  check_free(s.name);
  if (auto last = last_version_.find(s.name); last != last_version_.end())
    s.version = std::max(s.version, last->second + 1);
  return commit(std::move(s));
}

std::shared_ptr<const Scenario> ScenarioStore::set_fields(
    const std::string& name, const std::vector<std::pair<std::string, std::string>>& edits) {
  check_writable(name);
  std::lock_guard<std::mutex> lock(mu_);
  return commit(edited(name, edits));
}

Scenario ScenarioStore::preview_fields(const std::string& name,
                                       const std::vector<std::pair<std::string, std::string>>& edits) const {
  check_writable(name);
  std::lock_guard<std::mutex> lock(mu_);
  return edited(name, edits);
}

Scenario ScenarioStore::edited(const std::string& name,
                               const std::vector<std::pair<std::string, std::string>>& edits) const {
  auto it = scenarios_.find(name);
  if (it == scenarios_.end()) throw ScenarioNotFound("no scenario named '" + name + "'");
  if (edits.empty()) throw std::invalid_argument("no fields to set");
  json doc = json::parse(scenario_to_json(*it->second));
  std::vector<std::string> problems;
  for (const auto& [key, value] : edits) {
    try {
      json parsed;
      try {
        parsed = json::parse(value);
      } catch (const json::parse_error&) {
        parsed = value;  // a bare word: a string
      } catch (const json::out_of_range&) {
        throw std::invalid_argument(key + " = " + value + ": the number is out of range");
      }
      json& slot = resolve(doc, key);
      // By where the key leads, not how it is spelt (".name", "name." and "" reach the root's).
      if (&slot == &doc || &slot == &doc["name"] || &slot == &doc["version"])
        throw std::invalid_argument("'" + key + "': " + (&slot == &doc ? "names the whole scenario" : "cannot be set") +
                                    " (create a copy to rename; versions are assigned)");
      if (!slot.is_null() && slot.type() != parsed.type() && !(slot.is_number() && parsed.is_number()))
        throw std::invalid_argument(key + " = " + value + ": expected a " + slot.type_name() +
                                    ", got a " + parsed.type_name());
      slot = parsed;
    } catch (const std::invalid_argument& e) {
      problems.push_back(e.what());
    }
  }
  if (!problems.empty()) {
    std::string all;
    for (const std::string& p : problems) all += (all.empty() ? "" : "; ") + p;
    throw std::invalid_argument(all);
  }
  Scenario s;
  try {
    s = decode_scenario_json(doc.dump(), "scenario '" + name + "'");  // commit() validates
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  s.version = it->second->version + 1;
  return s;
}

void ScenarioStore::remove(const std::string& name) {
  check_writable(name);
  std::lock_guard<std::mutex> lock(mu_);
  if (!scenarios_.count(name)) throw ScenarioNotFound("no scenario named '" + name + "'");
  if (!dir_.empty() && ::unlink(path_for(name).c_str()) != 0 && errno != ENOENT)
    throw std::runtime_error("cannot delete '" + path_for(name) + "': " + errno_text());
  scenarios_.erase(name);
}

}  // namespace langground::sim
