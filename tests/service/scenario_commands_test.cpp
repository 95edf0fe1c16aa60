// The scenario commands without DDS: permissions, validation with the art, nothing changed on
// rejection, and the generation counter envs watch.
#include "server/service/scenario_commands.h"

#include <gtest/gtest.h>

#include "idl/langground.h"
#include "server/render/assets.h"

namespace langground::service {
namespace {

struct Fixture {
  sim::ScenarioStore store;
  ScenarioArt art{render::default_wad_path()};
  ScenarioCommands commands;
  explicit Fixture(EditPolicy policy) : commands(store, art, std::move(policy), "unit") {}

  wire::Reply run(wire::RequestKind kind, const std::string& name,
                  std::vector<std::pair<std::string, std::string>> edits = {},
                  const std::string& token = "", const std::string& source = "") {
    wire::Request req;
    req.kind(kind);
    req.scenario().name(name);
    req.scenario().source(source);
    req.scenario().editor_token(token);
    for (auto& [k, v] : edits) {
      wire::FieldEdit e;
      e.key(k);
      e.value(v);
      req.scenario().edits().push_back(e);
    }
    wire::Reply reply;
    commands.handle(req, reply);
    return reply;
  }
};

TEST(ScenarioArt, ListsEveryMissingPieceWithItsField) {
  ScenarioArt art(render::default_wad_path());
  sim::Scenario s = sim::benchmark_scenario();
  EXPECT_TRUE(art.missing(s).empty());
  s.room.wall_texture = "NOTEXTUR";
  s.room.floor_flat = "NOFLAT";
  s.classes[4].sprite = "ZZZZ";
  const std::vector<std::string> m = art.missing(s);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_NE(m[0].find("room.wall_texture = 'NOTEXTUR'"), std::string::npos) << m[0];
  EXPECT_NE(m[1].find("room.floor_flat = 'NOFLAT'"), std::string::npos) << m[1];
  EXPECT_NE(m[2].find("classes[4] ('" + s.classes[4].name + "').sprite = 'ZZZZ'"), std::string::npos) << m[2];
}

TEST(ScenarioArt, EnvsOfOneArtShareOneAssets) {
  ScenarioArt art(render::default_wad_path());
  sim::Scenario a = sim::benchmark_scenario();
  sim::Scenario b = a;
  b.name = "other";
  b.max_steps = 7;  // not art
  EXPECT_EQ(art.assets(a).get(), art.assets(b).get());
  b.classes[0].sprite = "CEYE";
  b.classes[0].frames = {sim::SpriteFrame{}};
  EXPECT_NE(art.assets(a).get(), art.assets(b).get());
}

TEST(ScenarioCommands, ReadOnlyByDefaultButListAndGetWork) {
  Fixture f(EditPolicy{});
  wire::Reply r = f.run(wire::REQUEST_SCENARIO_LIST, "");
  EXPECT_EQ(r.error(), wire::ERROR_NONE);
  ASSERT_EQ(r.scenarios().size(), 1u);
  EXPECT_TRUE(r.scenarios()[0].read_only());
  r = f.run(wire::REQUEST_SCENARIO_GET, "benchmark");
  EXPECT_EQ(r.error(), wire::ERROR_NONE);
  EXPECT_EQ(r.scenario_json(), sim::scenario_to_json(sim::benchmark_scenario()));
  r = f.run(wire::REQUEST_SCENARIO_CREATE, "mine");
  EXPECT_EQ(r.error(), wire::ERROR_PERMISSION_DENIED);
  EXPECT_NE(r.message().find("--allow-edit"), std::string::npos) << r.message();
  EXPECT_EQ(f.commands.generation(), 0u);
  EXPECT_EQ(f.store.list().size(), 1u);
}

TEST(ScenarioCommands, TokenPolicy) {
  Fixture f(EditPolicy{false, "tok"});
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "a").error(), wire::ERROR_PERMISSION_DENIED);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "a", {}, "bad").error(), wire::ERROR_PERMISSION_DENIED);
  const wire::Reply ok = f.run(wire::REQUEST_SCENARIO_CREATE, "a", {}, "tok");
  EXPECT_EQ(ok.error(), wire::ERROR_NONE) << ok.message();
  EXPECT_EQ(f.commands.generation(), 1u);
}

TEST(ScenarioCommands, RejectedSetNamesEveryProblemAndChangesNothing) {
  Fixture f(EditPolicy{true, ""});
  ASSERT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "mine").error(), wire::ERROR_NONE);
  const std::string before = f.store.get_json("mine");
  const uint64_t generation = f.commands.generation();
  const wire::Reply r = f.run(wire::REQUEST_SCENARIO_SET, "mine",
                              {{"episode.max_steps", "0"}, {"room.ceiling_flat", "NOCEIL"},
                               {"classes[1].sprite", "QQQQ"}});
  EXPECT_EQ(r.error(), wire::ERROR_SCENARIO_INVALID);
  for (const char* needle : {"episode.max_steps = 0", "room.ceiling_flat = 'NOCEIL'",
                             "classes[1]", "sprite = 'QQQQ'", "nothing was changed"})
    EXPECT_NE(r.message().find(needle), std::string::npos) << needle << " not in " << r.message();
  EXPECT_EQ(f.store.get_json("mine"), before);
  EXPECT_EQ(f.commands.generation(), generation);
  const wire::Reply ok = f.run(wire::REQUEST_SCENARIO_SET, "mine", {{"episode.max_steps", "12"}});
  EXPECT_EQ(ok.error(), wire::ERROR_NONE) << ok.message();
  ASSERT_EQ(ok.scenarios().size(), 1u);
  EXPECT_EQ(ok.scenarios()[0].version(), 2u);
  EXPECT_EQ(f.store.get("mine")->max_steps, 12);
  EXPECT_EQ(f.commands.generation(), generation + 1);
}

TEST(ScenarioCommands, ErrorCodes) {
  Fixture f(EditPolicy{true, ""});
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_GET, "ghost").error(), wire::ERROR_SCENARIO_NOT_FOUND);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_DELETE, "benchmark").error(), wire::ERROR_SCENARIO_READ_ONLY);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "x", {}, "", "ghost").error(),
            wire::ERROR_SCENARIO_NOT_FOUND);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "x").error(), wire::ERROR_NONE);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "x").error(), wire::ERROR_SCENARIO_EXISTS);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_CREATE, "bad name!").error(), wire::ERROR_SCENARIO_INVALID);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_DELETE, "x").error(), wire::ERROR_NONE);
  EXPECT_EQ(f.run(wire::REQUEST_SCENARIO_DELETE, "x").error(), wire::ERROR_SCENARIO_NOT_FOUND);
}

}  // namespace
}  // namespace langground::service
