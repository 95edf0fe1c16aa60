#include "server/render/egl_shaders.h"

namespace langground::render {

// Shared by every fragment shader: palette indices are integer (R8UI/RG8UI) texels; u_lookup is
// Doom's palette[colormap[level][index]] (exact k/255 colours) as a 256 x 32 RGBA8 table
// indexed by (index, level), so the light lookup is one fetch. The colormap level is lighting.h's
//   level = clamp(floor(shade - min(max_diminish, visibility / depth)), 0, 31)
// with shade = light_shade(light_level, kind) computed on the CPU by lighting.h itself; the
// shaders pass 1 / depth (so the light costs no division).
#define LANGGROUND_FRAGMENT_PROLOGUE                                                 \
  "#version 330 core\n"                                                              \
  "uniform sampler2D u_lookup;\n"                                                    \
  "uniform vec2 u_vis;  // (visibility, max diminish)\n"                             \
  "out vec4 o_color;\n"                                                              \
  /* Texel coordinates that are exact integers in exact arithmetic (frequent in axis-aligned */ \
  /* views from integer positions) come out a rounding error low in float32; this nudge makes */ \
  /* floor() resolve them as exact arithmetic does; 1/4096 texel is far below a visible shift. */ \
  "const float kTexelBias = 1.0 / 4096.0;\n"                                                    \
  "int palette_index(uint texel) { return int(texel); }\n"           \
  "int light_level(float shade, float inverse_depth) {\n"                            \
  "  float diminish = min(u_vis.y, u_vis.x * inverse_depth);\n"                      \
  "  return clamp(int(floor(shade - diminish)), 0, 31);\n"                           \
  "}\n"                                                                              \
  "vec4 shaded(uint texel, int level) {\n"                                          \
  "  return texelFetch(u_lookup, ivec2(palette_index(texel), level), 0);\n"          \
  "}\n"

// Walls: u_view maps a camera-relative position (map units, eye at the origin) to clip space with
// the wall sampling phase of camera.h (clip w = view-space forward depth).
const char* const kWallVertexShader = R"glsl(
#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec2 a_texcoord;
layout(location = 2) in int a_kind;
uniform mat4 u_view;
uniform vec3 u_eye;
uniform float u_shade[2];  // by kind: wall of constant y, wall of constant x
out vec2 v_texcoord;
flat out float v_shade;
void main() {
  vec3 rel = a_position - u_eye;
  v_texcoord = a_texcoord;
  v_shade = u_shade[a_kind];
  gl_Position = u_view * vec4(rel, 1.0);
}
)glsl";

// Top-pegged texel (u mod width, v mod height), lit by the depth of the wall at this pixel:
// gl_FragCoord.w is 1 / clip w, i.e. exactly 1 / view depth.
const char* const kWallFragmentShader = LANGGROUND_FRAGMENT_PROLOGUE R"glsl(
in vec2 v_texcoord;
flat in float v_shade;
uniform usampler2D u_wall;  // texel (x, y) of the wall texture at (y, x): column-major data
uniform vec2 u_wall_size;  // (width, height) in texels
float wrap(float t, float n) { return t - n * floor(t / n); }
void main() {
  vec2 t = floor(v_texcoord + kTexelBias);
#ifdef WALL_SIZE_POW2
  ivec2 mask = ivec2(u_wall_size) - 1;  // power-of-two sizes wrap by masking (two's complement)
  uint texel = texelFetch(u_wall, ivec2(t.yx) & mask.yx, 0).r;
#else
  uint texel = texelFetch(u_wall, ivec2(wrap(t.y, u_wall_size.y), wrap(t.x, u_wall_size.x)), 0).r;
#endif
  o_color = shaded(texel, light_level(v_shade, gl_FragCoord.w));
}
)glsl";

// Floor and ceiling: one full-screen triangle at the far plane, drawn where no wall is (the depth
// test), so the flats fill exactly the rows above and below each wall column, with no gap.
const char* const kFlatVertexShader = R"glsl(
#version 330 core
void main() {
  vec2 corner = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(corner, 1.0, 1.0);
}
)glsl";

// Each pixel casts its own ray with the flat sampling phase of camera.h, as Doom's spans do: row
// offset off = (y + 0.5 - cy) / fy, column slope t = (x + 0.5 - cx) / fx; the plane below
// (off > 0) or above is hit at view depth d = height / |off|, map point
// eye + d * (forward + t * right); texel (floor(x) & 63, floor(-y) & 63), lit by d.
const char* const kFlatFragmentShader = LANGGROUND_FRAGMENT_PROLOGUE R"glsl(
uniform usampler2D u_flats;     // 64 x 128: floor in rows 0-63, ceiling in rows 64-127
uniform vec4 u_flat_camera;    // (cx, cy, 1 / fx, fy) of the flat sampling phase
uniform vec2 u_eye_xy;
uniform vec2 u_forward;        // (cos yaw, sin yaw)
uniform vec4 u_planes;         // (ceiling - eye, eye - floor, and 1 / (height * fy) of each)
uniform float u_flat_shade;
void main() {
  // The framebuffer holds the image top row first, so gl_FragCoord is the image position.
  float dy = gl_FragCoord.y - u_flat_camera.y;  // off * fy
  bool floor_plane = dy > 0.0;
  float height = floor_plane ? u_planes.y : u_planes.x;
  float d = height > 0.0 ? height * u_flat_camera.w / abs(dy) : 0.0;
  float t = (gl_FragCoord.x - u_flat_camera.x) * u_flat_camera.z;
  vec2 ray = vec2(u_forward.x + t * u_forward.y, u_forward.y - t * u_forward.x);
  vec2 p = u_eye_xy + d * ray;
  ivec2 texel = ivec2(floor(vec2(p.x, -p.y) + kTexelBias)) & 63;  // two's complement ints
  uint index = texelFetch(u_flats, ivec2(texel.x, texel.y + (floor_plane ? 0 : 64)), 0).r;
  float inverse_depth = abs(dy) * (floor_plane ? u_planes.w : u_planes.z);
  o_color = shaded(index, light_level(u_flat_shade, inverse_depth));
}
)glsl";

// Sprites: screen-aligned rectangles (a camera-facing patch projects to one), placed on the CPU
// by project_sprite() (sprite_projection.h), the software backend's own placement: the rectangle
// covers pixel columns [i0, i1) and rows [j0, j1), the first pixel centres at or after the
// patch's projected left and top edges. Texture u is the pixel centre's distance from the left
// edge in texels; texture v steps down the rows in 16.16 fixed point from the first row, as in
// Doom (and the software backend), with the same integers.
const char* const kSpriteVertexShader = R"glsl(
#version 330 core
layout(location = 0) in vec2 a_corner;  // in normalised device coordinates
layout(location = 1) in vec2 a_columns;  // (left edge x, texels per pixel x)
layout(location = 2) in ivec4 a_patch;
layout(location = 3) in float a_depth;
layout(location = 4) in ivec3 a_rows;    // (v of the first row in 16.16, v step per row, first row)
flat out vec2 v_columns;
flat out ivec3 v_rows;
flat out ivec4 v_patch;
flat out float v_depth;
void main() {
  v_columns = a_columns;
  v_rows = a_rows;
  v_patch = a_patch;
  v_depth = a_depth;
  gl_Position = vec4(a_corner, 0.0, 1.0);
}
)glsl";

// Alpha test: texels with no post (opaque == 0) are discarded. Clipping by the walls is Doom's, per
// column: the sprite is hidden in a column whose wall (cast along the column's wall-phase ray) is
// not farther than the sprite. The light level is per sprite.
const char* const kSpriteFragmentShader = LANGGROUND_FRAGMENT_PROLOGUE R"glsl(
flat in vec2 v_columns;
flat in ivec3 v_rows;
flat in ivec4 v_patch;          // (atlas row of column 0, width, height, colormap level)
flat in float v_depth;          // the sprite's view depth
uniform usampler2D u_sprites;   // RG: (index, opaque); patch column x is atlas row v_patch.x + x
uniform vec2 u_wall_column;     // (cx, 1 / fx) of the wall sampling phase
uniform vec2 u_eye_xy;
uniform vec2 u_forward;
uniform vec4 u_room;            // (x0, x1, y0, y1)
float wall_depth() {
  float t = (gl_FragCoord.x - u_wall_column.x) * u_wall_column.y;
  vec2 ray = vec2(u_forward.x + t * u_forward.y, u_forward.y - t * u_forward.x);
  float sx = ray.x > 0.0 ? (u_room.y - u_eye_xy.x) / ray.x
           : ray.x < 0.0 ? (u_room.x - u_eye_xy.x) / ray.x : 1e30;
  float sy = ray.y > 0.0 ? (u_room.w - u_eye_xy.y) / ray.y
           : ray.y < 0.0 ? (u_room.z - u_eye_xy.y) / ray.y : 1e30;
  return max(min(sx, sy), 1e-3);
}
void main() {
  if (wall_depth() <= v_depth) discard;
  int x = clamp(int(floor((gl_FragCoord.x - v_columns.x) * v_columns.y + kTexelBias)), 0,
                v_patch.y - 1);
  int v = v_rows.x + (int(gl_FragCoord.y) - v_rows.z) * v_rows.y;
  int y = min(v >> 16, v_patch.z - 1);
  uvec2 texel = texelFetch(u_sprites, ivec2(y, v_patch.x + x), 0).rg;
  if (texel.g == 0u) discard;
  o_color = shaded(texel.r, v_patch.w);
}
)glsl";

#undef LANGGROUND_FRAGMENT_PROLOGUE

}  // namespace langground::render
