#include "server/render/camera.h"

#include "server/sim/kinematics.h"

namespace langground::render {

Camera make_camera(const sim::EpisodeState& state, const sim::Scenario& scenario, int width,
                   int height) {
  Camera c;
  c.width = width;
  c.height = height;
  c.x = state.agent.x;
  c.y = state.agent.y;
  c.z = scenario.room.floor_z + sim::eye_z(state.agent, scenario.agent.eye_height, state.tic);
  const double yaw = sim::bam_to_radians(state.agent.angle);
  c.cos_yaw = std::cos(yaw);
  c.sin_yaw = std::sin(yaw);
  c.fx = CameraModel::kRefFx * width / CameraModel::kRefWidth;
  c.fy = CameraModel::kRefFy * height / CameraModel::kRefHeight;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

}  // namespace langground::render
