// The agent's camera, shared by every render backend so that they project identically.
//
// The benchmark's view is defined once, at the reference's 16:9 screen of 400x225 pixels: a
// pinhole with f_x = 150 and f_y = 180 pixels (Doom's pixels are 1.2 times taller than wide) and
// the principal point at the image centre. Any other output size shows the same view scaled to it
// (f_x = 150 * W / 400, f_y = 180 * H / 225), so 64x64 is the squeezed view the models see.
//
// Conventions: map coordinates are Doom's (x east, y north, z up, map units). Image coordinates are
// continuous with the origin at the top-left corner of pixel (0, 0); pixel (i, j) has its centre at
// (i + 0.5, j + 0.5). View space: `forward` along the yaw, `right` 90 degrees clockwise from it
// (seen from above), `up` = +z.
#pragma once

#include <cmath>

#include "server/sim/env.h"
#include "server/sim/scenario.h"

namespace langground::render {

struct CameraModel {
  static constexpr double kRefWidth = 400.0;
  static constexpr double kRefHeight = 225.0;
  static constexpr double kRefFx = 150.0;
  static constexpr double kRefFy = 180.0;
};

// Sub-pixel sampling phase of each kind of surface, in output pixels: the surface is projected with
// the principal point moved by (dx, dy). Fitted to the reference frame (the real engine samples
// walls, flats and sprites at slightly different points within a pixel) on a 0.1-0.5 pixel grid:
// with them the software backend reproduces 99% of the reference's wall pixels and 98% of its
// flat pixels exactly (tests/render/fidelity_test.cpp); without (all zero) about 50%. Sprites are
// the least certain (the best dx differs by object, from -0.4 to +0.2; -0.1 is best over all five).
struct SamplingPhase {
  double dx = 0, dy = 0;
};
constexpr SamplingPhase kWallPhase{0.5, -0.5};
constexpr SamplingPhase kFlatPhase{-0.5, 0.0};
constexpr SamplingPhase kSpritePhase{-0.1, -0.5};

struct Camera {
  int width = 0, height = 0;
  double x = 0, y = 0, z = 0;        // eye position (map units)
  double cos_yaw = 1, sin_yaw = 0;   // facing direction (x, y) in the map
  double fx = 0, fy = 0;             // focal lengths in pixels
  double cx = 0, cy = 0;             // principal point in image coordinates (W/2, H/2)

  // The same camera with the principal point moved by `p` (see SamplingPhase).
  Camera shifted(SamplingPhase p) const {
    Camera c = *this;
    c.cx += p.dx;
    c.cy += p.dy;
    return c;
  }

  // View-space coordinates of a map point.
  double forward_of(double px, double py) const { return (px - x) * cos_yaw + (py - y) * sin_yaw; }
  double right_of(double px, double py) const { return (px - x) * sin_yaw - (py - y) * cos_yaw; }
  // Image x (continuous) of a map point at view depth `forward` > 0.
  double screen_x(double right, double forward) const { return cx + fx * right / forward; }
  // Image y (continuous) of height `pz` at view depth `forward` > 0.
  double screen_y(double pz, double forward) const { return cy - fy * (pz - z) / forward; }
};

// The first pixel (column or row) whose centre lies at or past image coordinate `edge`: a surface
// spanning [a, b) covers pixels [first_pixel_from(a), first_pixel_from(b)).
inline int first_pixel_from(double edge) { return int(std::ceil(edge - 0.5)); }

// The camera for `state` at the given output size: eye at the agent, height
// floor_z + eye_z(agent, eye_height, tic) (Doom's view bob), yaw = the agent's angle.
Camera make_camera(const sim::EpisodeState& state, const sim::Scenario& scenario, int width,
                   int height);

}  // namespace langground::render
