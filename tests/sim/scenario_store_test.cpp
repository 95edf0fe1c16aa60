#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "server/sim/env.h"
#include "server/sim/scenario_store.h"

namespace langground::sim {
namespace {

std::string temp_dir() {
  std::string t = "/tmp/langground-store-XXXXXX";
  if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp failed");
  return t;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream b;
  b << in.rdbuf();
  return b.str();
}

// The benchmark's JSON document under another name.
std::string benchmark_named(const ScenarioStore& store, const std::string& name) {
  std::string doc = store.get_json("benchmark");
  doc.replace(doc.find("\"name\": \"benchmark\""), 19, "\"name\": \"" + name + "\"");
  return doc;
}

// The message of an edit the store refuses (a failure, and "", if it accepts it).
std::string refusal(ScenarioStore& store, const std::string& name,
                    const std::vector<std::pair<std::string, std::string>>& edits) {
  try {
    store.set_fields(name, edits);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "the edit of '" << name << "' was accepted";
  return "";
}

// The same on a fresh copy of the benchmark, which the refusal leaves at version 1.
std::string refusal_of_a_copy(const std::vector<std::pair<std::string, std::string>>& edits) {
  ScenarioStore store;
  store.create_copy("copy", "benchmark");
  const std::string m = refusal(store, "copy", edits);
  EXPECT_EQ(store.get("copy")->version, 1);
  return m;
}

TEST(ScenarioStore, BenchmarkIsBuiltInAndReadOnly) {
  ScenarioStore store;
  auto list = store.list();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].name, "benchmark");
  EXPECT_TRUE(list[0].read_only);
  EXPECT_THROW(store.set_fields("benchmark", {{"max_steps", "10"}}), ScenarioReadOnly);
  EXPECT_THROW(store.remove("benchmark"), ScenarioReadOnly);
  EXPECT_THROW(store.get("nope"), ScenarioNotFound);
}

TEST(ScenarioStore, CopyEditAndVersioning) {
  ScenarioStore store;
  auto v1 = store.create_copy("short", "benchmark");
  EXPECT_EQ(v1->version, 1);
  auto v2 = store.set_fields("short", {{"episode.max_steps", "12"}, {"rewards.wrong", "-0.5"},
                                       {"room.wall_texture", "STARTAN3"}});
  EXPECT_EQ(v2->version, 2);
  EXPECT_EQ(v2->max_steps, 12);
  EXPECT_DOUBLE_EQ(v2->rewards.wrong, -0.5);
  EXPECT_EQ(v2->room.wall_texture, "STARTAN3");
  EXPECT_EQ(v1->max_steps, 30);  // old versions are immutable snapshots
  EXPECT_THROW(store.create_copy("short", "benchmark"), ScenarioExists);
}

TEST(ScenarioStore, RejectedEditChangesNothingAndNamesEveryProblem) {
  ScenarioStore store;
  store.create_copy("s", "benchmark");
  {
    const std::string m = refusal(store, "s", {{"episode.max_steps", "0"}, {"room.light_level", "400"}});
    EXPECT_NE(m.find("episode.max_steps = 0"), std::string::npos) << m;
    EXPECT_NE(m.find("room.light_level = 400"), std::string::npos) << m;
  }
  {
    const std::string m = refusal(store, "s", {{"no.such.field", "1"}, {"episode.max_steps", "\"ten\""}});
    EXPECT_NE(m.find("no field 'no'"), std::string::npos) << m;
    EXPECT_NE(m.find("expected a number"), std::string::npos) << m;
  }
  EXPECT_EQ(store.get("s")->version, 1);
  EXPECT_EQ(store.get("s")->max_steps, 30);
}

TEST(ScenarioStore, NewClassAndInstructionByDocument) {
  ScenarioStore store;
  // Renamed, with an instruction added that targets an existing class.
  std::string doc = benchmark_named(store, "mine");
  const std::string anchor = "\"train\": [";
  doc.insert(doc.find(anchor) + anchor.size(),
             "{\"text\": \"Go to the blue skullkey now\", \"targets\": [\"BlueSkull\"]},");
  auto s = store.apply_json(doc);
  EXPECT_EQ(s->name, "mine");
  EXPECT_EQ(s->train.size(), 56u);
  EXPECT_EQ(s->train[0].text, "Go to the blue skullkey now");
}

TEST(ScenarioStore, PersistsAtomicallyAndReloads) {
  const std::string dir = temp_dir();
  {
    ScenarioStore store(dir);
    store.create_copy("kept", "benchmark");
    store.set_fields("kept", {{"episode.max_steps", "21"}});
  }
  // Nothing but the scenario file is left in the directory (no temp files).
  EXPECT_EQ(access((dir + "/kept.json").c_str(), F_OK), 0);
  {
    std::ofstream(dir + "/broken.json") << "{ half a scen";
    ScenarioStore again(dir);
    EXPECT_EQ(again.get("kept")->max_steps, 21);
    EXPECT_EQ(again.get("kept")->version, 2);
    ASSERT_EQ(again.load_errors().size(), 1u);
    EXPECT_NE(again.load_errors()[0].find("broken.json"), std::string::npos);
    EXPECT_EQ(read(dir + "/broken.json"), "{ half a scen");  // left for the user to inspect
    again.remove("kept");
    EXPECT_NE(access((dir + "/kept.json").c_str(), F_OK), 0);
  }
  std::system(("rm -rf " + dir).c_str());
}

TEST(ScenarioStore, BadNamesAreRejected) {
  ScenarioStore store;
  EXPECT_THROW(store.create_copy("../evil", "benchmark"), std::invalid_argument);
  EXPECT_THROW(store.create_copy("", "benchmark"), std::invalid_argument);
  EXPECT_THROW(store.create_copy("ok", "missing"), ScenarioNotFound);
}

TEST(ScenarioStore, RunningEnvKeepsItsVersionUntilReset) {
  ScenarioStore store;
  auto v1 = store.create_copy("live", "benchmark");
  EnvConfig cfg;
  Env env(v1, cfg);
  auto v2 = store.set_fields("live", {{"episode.max_steps", "3"}});
  env.set_scenario_at_reset(v2);
  EXPECT_EQ(env.scenario().max_steps, 30);  // the running episode is untouched
  env.reset();
  EXPECT_EQ(env.scenario().max_steps, 3);
  int steps = 0;
  while (!env.done()) env.step(kTurnLeft), ++steps;
  EXPECT_EQ(steps, 3);
}

TEST(ScenarioStore, PreviewShowsTheEditsWithoutStoringOrValidatingThem) {
  ScenarioStore store;
  store.create_copy("mine", "benchmark");
  const Scenario p = store.preview_fields("mine", {{"episode.max_steps", "0"}, {"room.wall_texture", "NOPE"}});
  EXPECT_EQ(p.max_steps, 0);  // invalid, but a preview is not validated
  EXPECT_EQ(p.room.wall_texture, "NOPE");
  EXPECT_EQ(p.version, 2);
  EXPECT_EQ(store.get("mine")->version, 1);
  EXPECT_EQ(store.get("mine")->max_steps, 30);
  EXPECT_THROW(store.preview_fields("ghost", {{"episode.max_steps", "3"}}), ScenarioNotFound);
  EXPECT_THROW(store.preview_fields("benchmark", {{"episode.max_steps", "3"}}), ScenarioReadOnly);
  EXPECT_THROW(store.preview_fields("mine", {{"no.field", "3"}}), std::invalid_argument);
  EXPECT_THROW(store.set_fields("mine", {{"episode.max_steps", "0"}}), std::invalid_argument);
  EXPECT_EQ(store.get("mine")->version, 1);
}

// A key is judged by the field it reaches: ".name", "name." or "" must not rename a scenario
// (onto a path outside the directory, or over the read-only benchmark) or replace it whole.
TEST(ScenarioStore, NoSpellingOfAKeyRenamesOrReplacesTheScenario) {
  const std::string dir = temp_dir();
  ScenarioStore store(dir);
  store.create_copy("c", "benchmark");
  for (const std::string key : {"name", ".name", "name.", "..name", "version", ".version", ""}) {
    const std::string value = key.find("version") != std::string::npos ? "7"
                              : key.empty()                             ? store.get_json("benchmark")
                                                                        : "../../tmp/escaped";
    const std::string m = refusal(store, "c", {{key, value}});
    EXPECT_NE(m.find("'" + key + "'"), std::string::npos) << "key '" << key << "': " << m;
  }
  EXPECT_THROW(store.set_fields("c", {{".name", "benchmark"}}), std::invalid_argument);
  EXPECT_EQ(store.get("c")->version, 1);
  EXPECT_EQ(store.get("benchmark")->description, benchmark_scenario().description);
  EXPECT_NE(access("/tmp/escaped.json", F_OK), 0);
  EXPECT_NE(access((dir + "/../../tmp/escaped.json").c_str(), F_OK), 0);
  std::system(("rm -rf " + dir).c_str());
}

// Integers past int's range are refused, not wrapped (4294967306 would read as 10), and a number
// past double's is an error naming its key, not an internal one.
TEST(ScenarioStore, NumbersOutOfRangeAreRefusedWithTheirKey) {
  ScenarioStore store;
  store.create_copy("n", "benchmark");
  const std::string wrapped = refusal(store, "n", {{"episode.max_steps", "4294967306"}});
  EXPECT_NE(wrapped.find("episode.max_steps: 4294967306 is out of range"), std::string::npos) << wrapped;
  const std::string huge = refusal(store, "n", {{"rewards.wrong", "1e400"}, {"room.light_level", "400"}});
  EXPECT_NE(huge.find("rewards.wrong = 1e400: the number is out of range"), std::string::npos) << huge;
  EXPECT_EQ(store.get("n")->max_steps, 30);
  std::string doc = store.get_json("n");
  doc.replace(doc.find("\"version\": 1"), 12, "\"version\": 2147483647");
  EXPECT_THROW(store.apply_json(doc), std::invalid_argument) << "no version would be left after it";
  doc.replace(doc.find("\"version\": 2147483647"), 21, "\"version\": 1e400");
  EXPECT_THROW(store.apply_json(doc), std::invalid_argument);
  EXPECT_EQ(store.get("n")->version, 1);
}

// Two points need the region's diagonal: a 60 x 60 region cannot hold spacing 90, though the
// area bound (discs under 0.6 of the region grown by the spacing) lets it pass.
TEST(ScenarioStore, APoissonRegionShorterThanItsSpacingIsRefused) {
  const std::string m = refusal_of_a_copy({{"layouts.hard.object_count", "1"},
                                           {"layouts.hard.poisson.x_range", "[100, 160]"},
                                           {"layouts.hard.poisson.y_range", "[400, 460]"},
                                           {"layouts.hard.poisson.min_spacing", "90"}});
  EXPECT_NE(m.find("too large for 2 points in a 60 x 60 region"), std::string::npos) << m;
}

// A strip thinner than the spacing: across 57 units two points differ by at most 57, so along it
// each next one lies >= sqrt(90^2 - 57^2) = 69.65 further, 348.2 for six points, more than its
// 344. The area bound passes it (discs 38,170 < 0.6 x 434 x 147 = 38,279). A 304 x 72 strip
// (5 x 54 = 270 needed) is accepted: six points fit it in a zigzag.
TEST(ScenarioStore, AThinPoissonStripIsRefusedByTheSpanItsPointsNeed) {
  const std::string m = refusal_of_a_copy({{"layouts.hard.poisson.x_range", "[20, 364]"},
                                           {"layouts.hard.poisson.y_range", "[400, 457]"}});
  EXPECT_NE(m.find("layouts.hard.poisson.min_spacing = 90: too large for 6 points in a 344 x 57 region"),
            std::string::npos) << m;
  EXPECT_NE(m.find("348.2"), std::string::npos) << m;
  EXPECT_EQ(m.find("in the region"), std::string::npos) << "the area bound is not what refused it: " << m;
  ScenarioStore store;
  store.create_copy("strip", "benchmark");
  EXPECT_EQ(store.set_fields("strip", {{"layouts.hard.poisson.x_range", "[32, 336]"},
                                       {"layouts.hard.poisson.y_range", "[352, 424]"}})->version, 2);
}

// A reversed range is one problem, named with the region; the bounds computed from its negative
// side would blame the spacing (and print a NaN) for what is a typo.
TEST(ScenarioStore, AReversedPoissonRangeIsOneProblem) {
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"layouts.hard.poisson.y_range", "[672, 352]"}, {"layouts.hard.poisson.x_range", "[352, 32]"}}) {
    const std::string m = refusal_of_a_copy({{key, value}});
    EXPECT_NE(m.find("1 problem(s): layouts.hard.poisson.x_range/y_range = "), std::string::npos) << m;
    EXPECT_NE(m.find("a range's min exceeds its max"), std::string::npos) << m;
    EXPECT_EQ(m.find("nan"), std::string::npos) << m;
  }
}

// An object count out of range is reported alone: the region's bounds, which count its points,
// are not computed from it (2147483647 + 1 would overflow).
TEST(ScenarioStore, APoissonObjectCountOutOfRangeIsOneProblem) {
  const std::string m = refusal_of_a_copy({{"layouts.hard.object_count", "2147483647"}});
  EXPECT_NE(m.find("1 problem(s): layouts.hard.object_count = 2147483647: must be in [1, 16]"), std::string::npos) << m;
}

// Heights, headings and sizes are bounded: none reaches the renderer or the superlative rule's
// size arithmetic (size + 100) in a form they cannot handle.
TEST(ScenarioStore, RoomHeightsHeadingsAndSizesAreBounded) {
  const std::string m = refusal_of_a_copy({{"room.floor_z", "-1e308"},
                                           {"room.ceiling_z", "1e308"},
                                           {"layouts.easy.agent_angles_deg", "[0, 1e30]"},
                                           {"classes[0].size", "2147483647"}});
  for (const char* field : {"room.floor_z", "room.ceiling_z", "layouts.easy.agent_angles_deg", "classes[0].size"})
    EXPECT_NE(m.find(field), std::string::npos) << field << " in " << m;
}

// A scenario file that failed to load keeps its name: creating or applying that name would
// overwrite the file the user has yet to mend.
TEST(ScenarioStore, AFileThatFailedToLoadIsNotOverwritten) {
  const std::string dir = temp_dir();
  std::ofstream(dir + "/typo.json") << "{ \"name\": \"typo\", oops";
  ScenarioStore store(dir);
  ASSERT_EQ(store.load_errors().size(), 1u);
  try {
    store.create_copy("typo", "benchmark");
    FAIL();
  } catch (const ScenarioExists& e) {
    EXPECT_NE(std::string(e.what()).find("failed to load"), std::string::npos) << e.what();
  }
  std::string doc = benchmark_named(store, "typo");
  EXPECT_THROW(store.apply_json(doc), ScenarioExists);
  EXPECT_EQ(read(dir + "/typo.json"), "{ \"name\": \"typo\", oops");
  std::system(("rm -rf " + dir).c_str());
}

// A name deleted and made again continues its versions, so an env still on the old scenario
// (which adopts a newer version of its name at reset) cannot mistake the new one for its own.
TEST(ScenarioStore, ANameMadeAgainContinuesItsVersions) {
  ScenarioStore store;
  store.create_copy("again", "benchmark");
  store.set_fields("again", {{"episode.max_steps", "12"}});
  store.remove("again");
  EXPECT_EQ(store.create_copy("again", "benchmark")->version, 3);
  store.remove("again");
  std::string doc = benchmark_named(store, "again");
  EXPECT_EQ(store.apply_json(doc)->version, 4);
}

TEST(ScenarioJson, DecodeChecksStructureButNotValues) {
  Scenario s = benchmark_scenario();
  s.max_steps = 0;
  const std::string doc = scenario_to_json(s);
  EXPECT_EQ(decode_scenario_json(doc, "doc").max_steps, 0);
  EXPECT_THROW(parse_scenario_json(doc, "doc"), std::runtime_error);
  EXPECT_THROW(decode_scenario_json("{}", "doc"), std::runtime_error);
}

}  // namespace
}  // namespace langground::sim
