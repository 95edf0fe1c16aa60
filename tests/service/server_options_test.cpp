#include "server/service/server_options.h"

#include <gtest/gtest.h>

#include "server/service/private_domain.h"

namespace langground::service {
namespace {

ServerOptions parse(std::vector<std::string> args) { return parse_server_args(args, nullptr); }

TEST(ServerOptions, DefaultsAreLoopbackOnly) {
  const ServerOptions o = parse({});
  EXPECT_EQ(o.transport.domain, 0);
  EXPECT_TRUE(o.transport.profile_file.empty());
  EXPECT_EQ(o.workers, 0);
  EXPECT_GE(o.transport.shm_segment_bytes, 8u << 20) << "room for large frames";
}

TEST(ServerOptions, ParsesEveryFlag) {
  bool help = false;
  const ServerOptions o = parse_server_args(
      {"--domain", "17", "--profile", "p.xml", "--profile-name", "wan", "--workers", "3",
       "--max-envs", "500", "--lease-ms", "2500", "--status-ms", "250", "--max-pixels", "10000",
       "--shm-mb", "64", "--name", "alpha", "--quiet", "--help"},
      &help);
  EXPECT_TRUE(help);
  EXPECT_EQ(o.transport.domain, 17);
  EXPECT_EQ(o.transport.profile_file, "p.xml");
  EXPECT_EQ(o.transport.profile_name, "wan");
  EXPECT_EQ(o.workers, 3);
  EXPECT_EQ(o.max_envs, 500);
  EXPECT_EQ(o.lease_ms, 2500);
  EXPECT_EQ(o.status_ms, 250);
  EXPECT_EQ(o.max_pixels, 10000);
  EXPECT_EQ(o.transport.shm_segment_bytes, 64u << 20);
  EXPECT_EQ(o.name, "alpha");
  EXPECT_TRUE(o.quiet);
}

TEST(ServerOptions, ScenarioFlags) {
  const ServerOptions def = parse({});
  EXPECT_TRUE(def.scenario_dir.empty());
  EXPECT_FALSE(def.allow_edit) << "scenarios are read-only unless enabled";
  EXPECT_TRUE(def.editor_token.empty());
  const ServerOptions o = parse({"--scenario-dir", "/tmp/s", "--allow-edit", "--editor-token", "t"});
  EXPECT_EQ(o.scenario_dir, "/tmp/s");
  EXPECT_TRUE(o.allow_edit);
  EXPECT_EQ(o.editor_token, "t");
}

void expect_rejected(std::vector<std::string> args, const std::string& needle) {
  try {
    parse(args);
    ADD_FAILURE() << "accepted " << args[0];
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ServerOptions, BadValuesAreNamed) {
  expect_rejected({"--domain", "233"}, "233");
  expect_rejected({"--domain", "x1"}, "'x1'");
  expect_rejected({"--workers"}, "needs a value");
  expect_rejected({"--editor-token", ""}, "--editor-token");
  expect_rejected({"--scenario-dir"}, "needs a value");
  expect_rejected({"--lease-ms", "5"}, "outside");
  expect_rejected({"--frobnicate"}, "--frobnicate");
}

// Each reservation holds its pair's lock until the process ends, so a second one (here, in the
// same process; elsewhere, another trainer or test) gets another pair from the same hint.
TEST(PrivateDomain, ReservedPairsAreDistinctAndInRange) {
  const int a = reserve_private_domain_pair(7);
  const int b = reserve_private_domain_pair(7);
  EXPECT_NE(a, b);
  for (int d : {a, b}) {
    EXPECT_GE(d, kPrivateDomainFirst);
    EXPECT_LE(d + 1, kPrivateDomainFirst + 2 * kPrivateDomainPairs - 1);
    EXPECT_EQ((d - kPrivateDomainFirst) % 2, 0) << d;
  }
}

}  // namespace
}  // namespace langground::service
