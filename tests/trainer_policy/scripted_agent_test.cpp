#include <gtest/gtest.h>

#include "trainer/policy/scripted_agent.h"

namespace langground::trainer {
namespace {

GroundTruth facing(double angle_deg) {
  GroundTruth t;
  t.agent_angle_deg = angle_deg;
  return t;
}

ObjectTruth at(double x, double y) {
  ObjectTruth o;
  o.x = x;
  o.y = y;
  return o;
}

// Bearings are counter-clockwise positive (left) in (-180, 180]: straight behind is +180 whichever
// way the arithmetic rounds, so the probe's left-to-right order does not flip there.
TEST(ScriptedAgent, RelativeBearingIsInItsHalfOpenRange) {
  EXPECT_DOUBLE_EQ(relative_bearing_deg(facing(0), at(0, 1)), 90.0);    // to the left
  EXPECT_DOUBLE_EQ(relative_bearing_deg(facing(0), at(0, -1)), -90.0);  // to the right
  EXPECT_DOUBLE_EQ(relative_bearing_deg(facing(350), at(1, 0)), 10.0);
  EXPECT_DOUBLE_EQ(relative_bearing_deg(facing(90), at(0, -1)), 180.0);  // -90 - 90 = -180 before
  EXPECT_DOUBLE_EQ(relative_bearing_deg(facing(0), at(-1, -0.0)), 180.0);
}

}  // namespace
}  // namespace langground::trainer
