// JSON <-> Scenario. The file format is documented by server/sim/data/benchmark.json itself.
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "server/sim/distractors.h"
#include "server/sim/scenario.h"

namespace langground::sim {

using nlohmann::json;

namespace {

// Reads fields with the JSON path in every error message.
class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {}

  const json& at(const std::string& key) const {
    if (!j_.is_object()) fail(path_, "expected an object");
    auto it = j_.find(key);
    if (it == j_.end()) fail(path_ + "." + key, "missing");
    return *it;
  }
  bool has(const std::string& key) const { return j_.is_object() && j_.contains(key); }
  Reader child(const std::string& key) const { return Reader(at(key), path_ + "." + key); }

  double number(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_number()) fail(path_ + "." + key, "expected a number, got " + v.dump());
    return v.get<double>();
  }
  double number_or(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }
  int integer(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_number_integer()) fail(path_ + "." + key, "expected an integer, got " + v.dump());
    // get<int>() would wrap a larger value (4294967306 read as 10).
    const bool fits = v.is_number_unsigned() ? v.get<uint64_t>() <= uint64_t(std::numeric_limits<int>::max())
                                             : v.get<int64_t>() >= std::numeric_limits<int>::min() &&
                                                   v.get<int64_t>() <= std::numeric_limits<int>::max();
    if (!fits)
      fail(path_ + "." + key, v.dump() + " is out of range (" + std::to_string(std::numeric_limits<int>::min()) +
                                  ".." + std::to_string(std::numeric_limits<int>::max()) + ")");
    return v.get<int>();
  }
  std::string string(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_string()) fail(path_ + "." + key, "expected a string, got " + v.dump());
    return v.get<std::string>();
  }
  std::string string_or(const std::string& key, const std::string& fallback) const {
    return has(key) ? string(key) : fallback;
  }
  bool boolean(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_boolean()) fail(path_ + "." + key, "expected true/false, got " + v.dump());
    return v.get<bool>();
  }
  std::vector<double> numbers(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_array()) fail(path_ + "." + key, "expected an array of numbers");
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number()) fail(path_ + "." + key, "expected numbers, got " + e.dump());
      out.push_back(e.get<double>());
    }
    return out;
  }
  std::pair<double, double> range(const std::string& key) const {
    std::vector<double> r = numbers(key);
    if (r.size() != 2) fail(path_ + "." + key, "expected [min, max]");
    return {r[0], r[1]};
  }
  const std::string& path() const { return path_; }
  [[noreturn]] static void fail(const std::string& where, const std::string& what) {
    throw std::runtime_error(where + ": " + what);
  }

 private:
  const json& j_;
  std::string path_;
};

ObjectClass read_class(const Reader& r) {
  ObjectClass c;
  c.name = r.string("name");
  c.type = r.string("type");
  c.color = r.string("color");
  c.size_word = r.string_or("size_word", "");
  c.size = r.integer("size");
  c.sprite = r.string("sprite");
  c.radius = r.number("radius");
  c.solid = r.boolean("solid");
  const json& frames = r.at("frames");
  if (!frames.is_array()) Reader::fail(r.path() + ".frames", "expected an array");
  for (size_t i = 0; i < frames.size(); ++i) {
    Reader f(frames[i], r.path() + ".frames[" + std::to_string(i) + "]");
    SpriteFrame sf;
    std::string letter = f.string("letter");
    if (letter.size() != 1) Reader::fail(f.path() + ".letter", "expected one letter, got '" + letter + "'");
    sf.letter = letter[0];
    sf.tics = f.integer("tics");
    sf.bright = f.boolean("bright");
    c.frames.push_back(sf);
  }
  return c;
}

Layout read_layout(const Reader& r) {
  Layout l;
  l.object_count = r.integer("object_count");
  if (r.has("agent_angles_deg")) l.agent_angles_deg = r.numbers("agent_angles_deg");
  if (r.has("poisson")) {
    Reader p = r.child("poisson");
    l.poisson = true;
    l.min_spacing = p.number("min_spacing");
    std::tie(l.region_x0, l.region_x1) = p.range("x_range");
    std::tie(l.region_y0, l.region_y1) = p.range("y_range");
  } else {
    std::vector<double> agent = r.numbers("agent");
    if (agent.size() != 2) Reader::fail(r.path() + ".agent", "expected [x, y]");
    l.agent = {agent[0], agent[1]};
    if (r.has("agent_angle_deg")) l.agent_angles_deg = {r.number("agent_angle_deg")};
    l.slot_y = r.numbers("slot_y");
    std::tie(l.x_min, l.x_max) = r.range("x_range");
  }
  return l;
}

std::vector<Instruction> read_instructions(const Reader& r, const std::string& key,
                                           const std::vector<ObjectClass>& classes) {
  const json& list = r.at(key);
  if (!list.is_array()) Reader::fail(r.path() + "." + key, "expected an array");
  std::vector<Instruction> out;
  for (size_t i = 0; i < list.size(); ++i) {
    Reader e(list[i], r.path() + "." + key + "[" + std::to_string(i) + "]");
    Instruction ins;
    ins.text = e.string("text");
    const json& targets = e.at("targets");
    if (!targets.is_array()) Reader::fail(e.path() + ".targets", "expected an array of class names");
    for (const json& t : targets) {
      if (!t.is_string()) Reader::fail(e.path() + ".targets", "expected class names, got " + t.dump());
      int idx = -1;
      for (size_t c = 0; c < classes.size(); ++c)
        if (classes[c].name == t.get<std::string>()) idx = static_cast<int>(c);
      if (idx < 0) Reader::fail(e.path() + ".targets", "unknown class '" + t.get<std::string>() + "'");
      ins.targets.push_back(idx);
    }
    derive_instruction_words(ins);
    out.push_back(std::move(ins));
  }
  return out;
}

json layout_json(const Layout& l) {
  json j;
  j["object_count"] = l.object_count;
  j["agent_angles_deg"] = l.agent_angles_deg;
  if (l.poisson) {
    j["poisson"] = {{"min_spacing", l.min_spacing},
                    {"x_range", {l.region_x0, l.region_x1}},
                    {"y_range", {l.region_y0, l.region_y1}}};
  } else {
    j["agent"] = {l.agent.x, l.agent.y};
    j["slot_y"] = l.slot_y;
    j["x_range"] = {l.x_min, l.x_max};
  }
  return j;
}

}  // namespace

Scenario parse_scenario_json(const std::string& text, const std::string& origin) {
  Scenario s = decode_scenario_json(text, origin);
  try {
    validate_scenario(s);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(origin + ": invalid scenario: " + e.what());
  }
  return s;
}

Scenario decode_scenario_json(const std::string& text, const std::string& origin) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e400
    throw std::runtime_error(origin + ": not valid JSON: " + e.what());
  }
  Scenario s;
  try {
    Reader r(root, "scenario");
    s.name = r.string("name");
    s.version = r.integer("version");
    s.description = r.string_or("description", "");
    Reader room = r.child("room");
    s.room.x0 = room.number("x0");
    s.room.x1 = room.number("x1");
    s.room.y0 = room.number("y0");
    s.room.y1 = room.number("y1");
    s.room.floor_z = room.number("floor_z");
    s.room.ceiling_z = room.number("ceiling_z");
    s.room.light_level = room.integer("light_level");
    s.room.wall_texture = room.string("wall_texture");
    s.room.floor_flat = room.string("floor_flat");
    s.room.ceiling_flat = room.string("ceiling_flat");
    Reader agent = r.child("agent");
    s.agent.radius = agent.number("radius");
    s.agent.eye_height = agent.number("eye_height");
    Reader episode = r.child("episode");
    s.max_steps = episode.integer("max_steps");
    s.tics_per_action = episode.integer("tics_per_action");
    Reader rewards = r.child("rewards");
    s.rewards.correct = rewards.number("correct");
    s.rewards.wrong = rewards.number("wrong");
    s.rewards.living = rewards.number("living");
    s.rewards.reach_distance = rewards.number("reach_distance");
    Reader layouts = r.child("layouts");
    s.easy = read_layout(layouts.child("easy"));
    s.medium = read_layout(layouts.child("medium"));
    s.hard = read_layout(layouts.child("hard"));
    const json& classes = r.at("classes");
    if (!classes.is_array()) Reader::fail("scenario.classes", "expected an array");
    for (size_t i = 0; i < classes.size(); ++i)
      s.classes.push_back(read_class(Reader(classes[i], "scenario.classes[" + std::to_string(i) + "]")));
    Reader ins = r.child("instructions");
    s.train = read_instructions(ins, "train", s.classes);
    s.test = read_instructions(ins, "test", s.classes);
  } catch (const json::exception& e) {
    throw std::runtime_error(origin + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(origin + ": " + e.what());
  }
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open scenario file '" + path + "'");
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_scenario_json(buf.str(), path);
}

std::string scenario_to_json(const Scenario& s) {
  json j;
  j["name"] = s.name;
  j["version"] = s.version;
  j["description"] = s.description;
  j["room"] = {{"x0", s.room.x0}, {"x1", s.room.x1}, {"y0", s.room.y0}, {"y1", s.room.y1},
               {"floor_z", s.room.floor_z}, {"ceiling_z", s.room.ceiling_z},
               {"light_level", s.room.light_level}, {"wall_texture", s.room.wall_texture},
               {"floor_flat", s.room.floor_flat}, {"ceiling_flat", s.room.ceiling_flat}};
  j["agent"] = {{"radius", s.agent.radius}, {"eye_height", s.agent.eye_height}};
  j["episode"] = {{"max_steps", s.max_steps}, {"tics_per_action", s.tics_per_action}};
  j["rewards"] = {{"correct", s.rewards.correct}, {"wrong", s.rewards.wrong},
                  {"living", s.rewards.living}, {"reach_distance", s.rewards.reach_distance}};
  j["layouts"] = {{"easy", layout_json(s.easy)}, {"medium", layout_json(s.medium)},
                  {"hard", layout_json(s.hard)}};
  json classes = json::array();
  for (const ObjectClass& c : s.classes) {
    json frames = json::array();
    for (const SpriteFrame& f : c.frames)
      frames.push_back({{"letter", std::string(1, f.letter)}, {"tics", f.tics}, {"bright", f.bright}});
    classes.push_back({{"name", c.name}, {"type", c.type}, {"color", c.color},
                       {"size_word", c.size_word}, {"size", c.size}, {"sprite", c.sprite},
                       {"frames", frames}, {"radius", c.radius}, {"solid", c.solid}});
  }
  j["classes"] = classes;
  auto instructions = [&](const std::vector<Instruction>& list) {
    json out = json::array();
    for (const Instruction& ins : list) {
      json targets = json::array();
      for (int t : ins.targets) targets.push_back(s.classes[t].name);
      out.push_back({{"text", ins.text}, {"targets", targets}});
    }
    return out;
  };
  j["instructions"] = {{"train", instructions(s.train)}, {"test", instructions(s.test)}};
  return j.dump(1);
}

}  // namespace langground::sim
