// The engine's measured player physics (shared/benchmark README): turn, thrust, momentum, collision.
#include <gtest/gtest.h>

#include <cmath>

#include "server/sim/kinematics.h"

namespace langground::sim {
namespace {

constexpr int kTicsPerStep = 5;

void hold(AgentState& a, int action, const Room& room, const std::vector<Obstacle>& solids) {
  for (int t = 0; t < kTicsPerStep; ++t) tic_agent(a, action, 16.0, room, solids);
}

AgentState start() {
  AgentState a;
  a.x = 128;
  a.y = 512;
  return a;
}

TEST(Kinematics, TurnIsSlowForFiveTicsThenFast) {
  Room room;
  AgentState a = start();
  hold(a, kTurnLeft, room, {});
  EXPECT_NEAR(bam_to_degrees(a.angle), 8.7891, 1e-4);
  hold(a, kTurnLeft, room, {});
  EXPECT_NEAR(bam_to_degrees(a.angle), 8.7891 + 17.5781, 1e-4);
  // Switching direction does not reset the held counter: a fast turn back.
  hold(a, kTurnRight, room, {});
  EXPECT_NEAR(bam_to_degrees(a.angle), 8.7891, 1e-4);
  // A forward step resets it: the next turn is slow again.
  hold(a, kMoveForward, room, {});
  hold(a, kTurnRight, room, {});
  EXPECT_NEAR(bam_to_degrees(a.angle), 0.0, 1e-4);
}

TEST(Kinematics, ForwardStepsFromRestMatchTheEngine) {
  Room room;
  AgentState a = start();
  const double expected[] = {10.3531, 22.5251, 29.9656, 34.5139, 37.2942, 38.9937};
  for (double e : expected) {
    const double x0 = a.x;
    hold(a, kMoveForward, room, {});
    EXPECT_NEAR(a.x - x0, e, 2e-3);  // the engine's 16.16 fixed point rounds slightly differently
    EXPECT_DOUBLE_EQ(a.y, 512.0);
  }
}

TEST(Kinematics, MomentumCoastsThroughNoTurnSteps) {
  Room room;
  room.x1 = 4096;  // far wall: nothing blocks
  AgentState a = start();
  for (int i = 0; i < 6; ++i) hold(a, kMoveForward, room, {});
  const double coast[] = {29.68, 18.14, 11.09, 6.78};
  for (double e : coast) {
    const double x0 = a.x, y0 = a.y;
    // Turning in place: the agent keeps sliding along its old momentum.
    hold(a, kTurnLeft, room, {});
    EXPECT_NEAR(std::hypot(a.x - x0, a.y - y0), e, 0.01);
  }
}

TEST(Kinematics, SolidThingStopsTheAgentAtTheMeasuredDistance) {
  Room room;
  AgentState a = start();
  std::vector<Obstacle> column{{256.0, 512.0, 16.0}};
  for (int i = 0; i < 12; ++i) hold(a, kMoveForward, room, column);
  EXPECT_NEAR(a.x, 223.37, 0.01);
  EXPECT_LT(a.x, 256.0 - 32.0);  // never inside the blocking box
}

TEST(Kinematics, WallStopsTheAgentAtTheMeasuredDistance) {
  Room room;
  AgentState a = start();
  for (int i = 0; i < 12; ++i) hold(a, kMoveForward, room, {});
  EXPECT_NEAR(a.x, 367.98, 0.01);
  EXPECT_DOUBLE_EQ(a.mom_x, 0.0);
}

TEST(Kinematics, WallSlideKeepsTheAlongWallComponent) {
  Room room;
  AgentState a = start();
  a.angle = degrees_to_bam(30.0);  // north-east, into the east wall at a slant
  for (int i = 0; i < 12; ++i) hold(a, kMoveForward, room, {});
  EXPECT_LE(a.x, 368.0);
  EXPECT_GT(a.y, 600.0);  // slid north along the wall instead of stopping
  EXPECT_LE(a.y, 704.0 - 16.0);
}

TEST(Kinematics, PickupsDoNotBlock) {
  Room room;
  AgentState a = start();
  // Pickups are simply not in the solids list: walking straight through (256, 512) is free.
  for (int i = 0; i < 8; ++i) hold(a, kMoveForward, room, {});
  EXPECT_GT(a.x, 300.0);
}

TEST(Kinematics, StandingStillHasNoBob) {
  AgentState a = start();
  for (int tic = 0; tic < 40; ++tic) EXPECT_DOUBLE_EQ(eye_z(a, 41.0, tic), 41.0);
  Room room;
  hold(a, kMoveForward, room, {});
  hold(a, kMoveForward, room, {});
  double lo = 1e9, hi = -1e9;
  for (int tic = 0; tic < 20; ++tic) {
    lo = std::min(lo, eye_z(a, 41.0, tic));
    hi = std::max(hi, eye_z(a, 41.0, tic));
  }
  EXPECT_LT(lo, 41.0);
  EXPECT_GT(hi, 41.0);
  EXPECT_LE(hi, 41.0 + 8.0 + 1e-9);  // bob amplitude is at most MAXBOB / 2
}

TEST(Kinematics, AnglesRoundTrip) {
  EXPECT_EQ(degrees_to_bam(0), 0u);
  EXPECT_EQ(degrees_to_bam(90), 1u << 30);
  EXPECT_EQ(degrees_to_bam(-90), 3u << 30);
  EXPECT_NEAR(bam_to_degrees(degrees_to_bam(123.456)), 123.456, 1e-6);
}

}  // namespace
}  // namespace langground::sim
