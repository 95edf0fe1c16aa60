// The `egl` render backend: the room, its flats and the object sprites drawn with desktop OpenGL
// 3.3 core into an offscreen framebuffer (RGBA8 + depth) on a headless EGL context
// (egl_context.h), read back as top-down RGB straight into the caller's buffer (the projection is
// flipped so the framebuffer's first row is the image's top row: no flip pass).
//
// It draws the same picture as the software backend, from the same shared definitions: the camera
// of camera.h (f_x = 150 W / 400, f_y = 180 H / 225, principal point at the centre, each kind of
// surface at its own sampling phase; the off-axis projection matrices reproduce it exactly), Doom's
// lighting of lighting.h (its formula per fragment, its start shade from lighting.h itself) and
// the animation rule animation_frame(). Pictures are palette-indexed R8UI textures read with
// texelFetch; colour is palette[colormap[level][index]], looked up from one 256 x 32 RGBA table.
//   - Walls: the four faces of the box, u along Doom's clockwise linedefs, v = ceiling - z.
//   - Floor and ceiling: a full-screen pass behind the walls that ray-casts each pixel (as Doom's
//     spans do), texel (floor(x) & 63, floor(-y) & 63).
//   - Sprites: camera-facing patches (anchored by their offsets) as screen-aligned rectangles,
//     alpha-tested, drawn far to near and clipped per column by the walls, as in Doom.
// tests/render/egl_agreement_test.cpp bounds the difference from the software backend.
//
// Everything (context, framebuffer, textures, buffers, shaders) is created by the constructor;
// render() allocates nothing. Threads: the constructor leaves the context unbound, so a renderer
// may be created on one thread and used on another; the first render() binds it to the calling
// thread and it stays bound there (re-binding every frame would cost about 10% at 64x64), so all
// later render() calls must come from that same thread (another thread gets a std::runtime_error
// naming EGL_BAD_ACCESS). Several renderers may share a thread.
//
// On Mesa's llvmpipe (CPU-only machines) the backend sets LP_NUM_THREADS=0 (rasterise in the
// calling thread) before the first eglInitialize unless the variable is already set: that is
// about 2x faster at 64x64 and lets one renderer per process scale across cores. All renderers in
// a process share one EGL display, and llvmpipe serialises contexts on one display, so run one
// renderer per process for parallel throughput on CPUs.
#pragma once

#include <memory>

#include "server/render/renderer.h"

namespace langground::render {

// Throws std::invalid_argument for a size outside [kMinSize, kMaxSize] and std::runtime_error,
// naming the failed EGL/GL call and its error code, if EGL or GL cannot be set up.
std::unique_ptr<Renderer> make_egl_renderer(std::shared_ptr<const Assets> assets,
                                            std::shared_ptr<const sim::Scenario> scenario,
                                            int width, int height);

}  // namespace langground::render
