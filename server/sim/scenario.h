// The scenario model: everything that defines a benchmark world (object classes, instructions,
// layouts, rewards, timing, room). Pure data plus a JSON loader/validator; no simulation here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace langground::sim {

enum class Difficulty { kEasy, kMedium, kHard };
enum class Split { kTrain, kTest };

const char* to_string(Difficulty d);
const char* to_string(Split s);
// Parse "easy"/"medium"/"hard" and "train"/"test"; throw std::invalid_argument naming the value.
Difficulty parse_difficulty(const std::string& text);
Split parse_split(const std::string& text);

// One animation frame of a sprite: lump NAME + letter + '0' (rotation 0).
struct SpriteFrame {
  char letter = 'A';
  int tics = -1;        // -1 = shown forever (a single-frame object)
  bool bright = false;  // full-bright: drawn with colormap 0 whatever the light
};

struct ObjectClass {
  std::string name;       // e.g. "ShortRedTorch"
  std::string type;       // torch, pillar, keycard, skullkey, armor
  std::string color;      // red, green, blue, yellow
  std::string size_word;  // short, tall or "" (none)
  int size = 0;           // the benchmark's absolute size number (for largest/smallest)
  std::string sprite;     // 4-letter Freedoom sprite name, e.g. "SMRT"
  std::vector<SpriteFrame> frames;
  double radius = 16.0;
  bool solid = true;      // solid objects block the agent; pickups do not
};

struct Instruction {
  std::string text;
  std::vector<int> targets;  // indices into Scenario::classes
  // "largest"/"smallest" instructions pick their correct object relative to the distractors.
  enum class Superlative { kNone, kLargest, kSmallest } superlative = Superlative::kNone;
  std::string color;  // the color word the instruction names ("" if none)
};

struct Point2 {
  double x = 0.0, y = 0.0;
};

struct Layout {
  int object_count = 5;
  // Possible agent headings (degrees, 0 = east, counter-clockwise); one is drawn per episode.
  std::vector<double> agent_angles_deg{0.0};
  // Row layouts (Easy/Medium): agent at `agent`; object slot k at y = slot_y[k], x uniform over the
  // integers in [x_min, x_max] (Easy: x_min == x_max).
  Point2 agent{128.0, 512.0};
  std::vector<double> slot_y{384, 448, 512, 576, 640};
  double x_min = 256.0, x_max = 256.0;
  // Poisson-disc layouts (Hard): the agent and the objects are object_count + 1 points with at
  // least min_spacing between any two, inside the region; the first point is the agent.
  bool poisson = false;
  double min_spacing = 90.0;
  double region_x0 = 32, region_x1 = 352, region_y0 = 352, region_y1 = 672;
};

struct Room {
  double x0 = 0, x1 = 384, y0 = 320, y1 = 704;
  double floor_z = 0, ceiling_z = 104;
  int light_level = 210;
  std::string wall_texture = "GSTONE1";
  std::string floor_flat = "FLAT1";
  std::string ceiling_flat = "CEIL4_1";
};

struct Rewards {
  double correct = 1.0;
  double wrong = -0.2;
  double living = 0.0;
  double reach_distance = 40.0;
};

struct AgentSpec {
  double radius = 16.0;
  double eye_height = 41.0;
};

struct Scenario {
  std::string name = "benchmark";
  int version = 1;
  std::string description;
  Room room;
  AgentSpec agent;
  std::vector<ObjectClass> classes;
  std::vector<Instruction> train;
  std::vector<Instruction> test;
  Layout easy, medium, hard;
  Rewards rewards;
  int max_steps = 30;
  int tics_per_action = 5;

  const Layout& layout(Difficulty d) const;
  const std::vector<Instruction>& instructions(Split s) const;
  // Index of a class by name, or -1.
  int find_class(const std::string& name) const;
};

// Load a scenario from a JSON file (see server/sim/data/benchmark.json for the format).
// Throws std::runtime_error naming the file and the offending field on any problem.
Scenario load_scenario_file(const std::string& path);
Scenario parse_scenario_json(const std::string& text, const std::string& origin);
// parse_scenario_json without validate_scenario: the document's structure is checked, its values
// are not (for callers that collect further problems, e.g. missing art, before validating).
Scenario decode_scenario_json(const std::string& text, const std::string& origin);
// The inverse of parse_scenario_json (round-trips exactly).
std::string scenario_to_json(const Scenario& s);

// Checks that the scenario is self-consistent (targets exist, every instruction can be posed,
// values in range). Throws std::invalid_argument listing every problem found.
void validate_scenario(const Scenario& s);

// The built-in benchmark scenario (server/sim/data/benchmark.json, path baked in at build time,
// overridable with LANGGROUND_DATA_DIR).
std::string default_data_dir();
const Scenario& benchmark_scenario();

}  // namespace langground::sim
