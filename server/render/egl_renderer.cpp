#include "server/render/egl_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/render/camera.h"
#include "server/render/egl_context.h"
#include "server/render/egl_gl.h"
#include "server/render/egl_shaders.h"
#include "server/render/lighting.h"
#include "server/render/software_renderer.h"  // animation_frame: one animation rule
#include "server/render/sprite_projection.h"

namespace langground::render {
namespace {

// Wall kinds as the wall shader numbers them.
enum WallKind : int32_t { kWallConstY = 0, kWallConstX = 1 };

struct WallVertex {
  float position[3];
  float texcoord[2];
  int32_t kind;
};

struct SpriteVertex {
  float corner[2];   // normalised device coordinates
  float columns[2];  // left edge x, texels per pixel x
  int32_t patch[4];  // atlas row of column 0, width, height, colormap level
  float depth;       // the sprite's view depth (for the per-column wall clip)
  int32_t rows[3];   // 16.16 v of the first row, v step per row, first row
};

// A sprite patch placed in the atlas.
struct AtlasPatch {
  int row0 = 0;  // atlas row of patch column 0
  SpritePatch patch;
};

// One animation frame of a class (animation_frame() picks which is shown).
struct ClassFrame {
  int patch = 0;  // into EglRenderer::patches_
  bool bright = false;
};

// Near clip plane of the wall projection (map units).
constexpr float kNearPlane = 1.0f;

// Vertex attribute `index` of the bound vertex array: `count` floats (or ints, read as integers
// by the shader) at byte `offset` of a vertex of `stride` bytes in the bound buffer.
void float_attribute(GLuint index, GLint count, size_t stride, size_t offset) {
  glEnableVertexAttribArray(index);
  glVertexAttribPointer(index, count, GL_FLOAT, GL_FALSE, static_cast<GLsizei>(stride),
                        reinterpret_cast<void*>(offset));
}
void int_attribute(GLuint index, GLint count, size_t stride, size_t offset) {
  glEnableVertexAttribArray(index);
  glVertexAttribIPointer(index, count, GL_INT, static_cast<GLsizei>(stride),
                         reinterpret_cast<void*>(offset));
}

class EglRenderer final : public Renderer {
 public:
  EglRenderer(std::shared_ptr<const Assets> assets, std::shared_ptr<const sim::Scenario> scenario,
              int width, int height);
  ~EglRenderer() override;

  void render(const sim::EpisodeState& state, uint8_t* rgb) override;
  Backend backend() const override { return Backend::kEgl; }

 private:
  void create_framebuffer();
  void create_textures();
  void create_wall_geometry();
  void create_sprite_buffer();
  void create_programs();
  GLuint upload_texture(GLenum internal_format, GLenum format, int w, int h, const void* data,
                        const char* what);
  void set_view_uniforms(const Camera& cam);
  int fill_sprites(const sim::EpisodeState& state, const Camera& cam);

  std::shared_ptr<const Assets> assets_;
  std::shared_ptr<const sim::Scenario> scenario_;
  EglContext context_;

  GLuint fbo_ = 0, color_rb_ = 0, depth_rb_ = 0;
  GLuint wall_tex_ = 0, flats_tex_ = 0, sprites_tex_ = 0, shade_tex_ = 0;
  GLuint wall_vao_ = 0, wall_vbo_ = 0, flat_vao_ = 0, sprite_vao_ = 0, sprite_vbo_ = 0;
  GLuint wall_program_ = 0, flat_program_ = 0, sprite_program_ = 0;
  // Per-frame uniforms.
  GLint wall_view_ = -1, wall_eye_ = -1;
  GLint flat_camera_ = -1, flat_eye_ = -1, flat_forward_ = -1, flat_planes_ = -1;
  GLint sprite_eye_xy_ = -1, sprite_forward_ = -1, sprite_wall_column_ = -1;
  GLsizei wall_vertices_ = 0;

  std::vector<AtlasPatch> patches_;
  std::vector<std::vector<ClassFrame>> class_frames_;  // by class index, as in ObjectClass::frames
  // Per-frame working memory, sized for the most objects a layout places.
  struct Visible {
    double depth;
    const sim::PlacedObject* object;
  };
  std::vector<Visible> visible_;
  std::vector<SpriteVertex> sprite_vertices_;  // 6 per visible object
  size_t max_objects_ = 0;
};

EglRenderer::EglRenderer(std::shared_ptr<const Assets> assets,
                         std::shared_ptr<const sim::Scenario> scenario, int width, int height)
    : Renderer(width, height), assets_(std::move(assets)), scenario_(std::move(scenario)) {
  // context_ is current on this thread from its constructor on.
  create_framebuffer();
  create_textures();
  create_wall_geometry();
  create_sprite_buffer();
  create_programs();

  // Fixed state: the context belongs to this renderer alone.
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
  // Walls write depth (< 1); the flat pass lies at the far plane (1) and fills the rest.
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);  // the view is flipped (see view_matrix), so winding is moot
  glDisable(GL_DITHER);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  gl_check("fixed render state");
  context_.release();
}

EglRenderer::~EglRenderer() {
  // GL objects die with the context (it shares nothing); delete them explicitly when it can be
  // made current here, so a long-lived process does not depend on driver clean-up.
  try {
    context_.make_current();
  } catch (const std::runtime_error&) {
    return;
  }
  const GLuint textures[] = {wall_tex_, flats_tex_, sprites_tex_, shade_tex_};
  glDeleteTextures(4, textures);
  const GLuint buffers[] = {wall_vbo_, sprite_vbo_};
  glDeleteBuffers(2, buffers);
  const GLuint arrays[] = {wall_vao_, flat_vao_, sprite_vao_};
  glDeleteVertexArrays(3, arrays);
  glDeleteProgram(wall_program_);
  glDeleteProgram(flat_program_);
  glDeleteProgram(sprite_program_);
  glDeleteFramebuffers(1, &fbo_);
  const GLuint renderbuffers[] = {color_rb_, depth_rb_};
  glDeleteRenderbuffers(2, renderbuffers);
}

void EglRenderer::create_framebuffer() {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (width_ > max_size || height_ > max_size) {
    throw std::runtime_error("GL: " + std::to_string(width_) + "x" + std::to_string(height_) +
                             " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_size));
  }
  glGenRenderbuffers(1, &color_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_rb_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width_, height_);
  glGenRenderbuffers(1, &depth_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width_, height_);
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  gl_check("creating the RGBA8 + DEPTH24 framebuffer");
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("GL: glCheckFramebufferStatus: framebuffer incomplete, status " +
                             gl_error_string(status));
  }
}

GLuint EglRenderer::upload_texture(GLenum internal_format, GLenum format, int w, int h,
                                   const void* data, const char* what) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (w <= 0 || h <= 0 || w > max_size || h > max_size) {
    throw std::runtime_error(std::string("GL: texture '") + what + "' of " + std::to_string(w) +
                             "x" + std::to_string(h) + " texels is empty or exceeds " +
                             "GL_MAX_TEXTURE_SIZE " + std::to_string(max_size));
  }
  GLuint tex = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  // Nearest, no mipmaps: the texture is complete with level 0 alone (texelFetch reads it).
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal_format), w, h, 0, format,
               GL_UNSIGNED_BYTE, data);
  gl_check(what);
  return tex;
}

void EglRenderer::create_textures() {
  const Assets& a = *assets_;
  const Picture& wall = a.wall;
  if (wall.index.size() != static_cast<size_t>(wall.width) * wall.height) {
    throw std::runtime_error("EGL renderer: wall texture has " + std::to_string(wall.index.size()) +
                             " texels, expected " + std::to_string(wall.width) + "x" +
                             std::to_string(wall.height));
  }
  // Column-major data is a row-major texture of (height x width): texel (x, y) sits at (y, x).
  wall_tex_ = upload_texture(GL_R8UI, GL_RED_INTEGER, wall.height, wall.width, wall.index.data(),
                             "wall texture (R8UI)");

  std::vector<uint8_t> flats(64 * 128);
  std::copy(a.floor.index.begin(), a.floor.index.end(), flats.begin());
  std::copy(a.ceiling.index.begin(), a.ceiling.index.end(), flats.begin() + 64 * 64);
  flats_tex_ = upload_texture(GL_R8UI, GL_RED_INTEGER, 64, 128, flats.data(), "flats (R8UI)");

  // Doom's light lookup palette[colormap[level][index]] as one RGBA8 table, texel (index, level).
  if (a.colormaps.size() < 256u * LightModel::kNumColormaps) {
    throw std::runtime_error("EGL renderer: COLORMAP from '" + a.wad_path + "' has " +
                             std::to_string(a.colormaps.size()) + " bytes, need at least " +
                             std::to_string(256 * LightModel::kNumColormaps));
  }
  std::vector<uint8_t> shade(256 * 4 * LightModel::kNumColormaps);
  for (int level = 0; level < LightModel::kNumColormaps; ++level) {
    const uint8_t* map = a.colormap(level);
    for (int i = 0; i < 256; ++i) {
      uint8_t* texel = shade.data() + 4 * (256 * level + i);
      const Rgb& c = a.palette[map[i]];
      texel[0] = c[0], texel[1] = c[1], texel[2] = c[2], texel[3] = 255;
    }
  }
  shade_tex_ = upload_texture(GL_RGBA8, GL_RGBA, 256, LightModel::kNumColormaps, shade.data(),
                              "light lookup palette[colormap] (RGBA8)");

  // The sprite atlas: every frame of every class, patch column x stored as one atlas row of
  // (index, opaque) texels, patches stacked one after another.
  const sim::Scenario& s = *scenario_;
  std::vector<const Picture*> pictures;
  std::vector<std::string> lumps;
  class_frames_.resize(s.classes.size());
  int atlas_width = 1, atlas_rows = 0;
  for (size_t c = 0; c < s.classes.size(); ++c) {
    const sim::ObjectClass& oc = s.classes[c];
    if (oc.frames.empty()) {
      throw std::runtime_error("EGL renderer: class '" + oc.name + "' has no sprite frames");
    }
    for (const sim::SpriteFrame& f : oc.frames) {
      const std::string lump = sprite_lump(oc, f);
      auto found = std::find(lumps.begin(), lumps.end(), lump);
      int patch = static_cast<int>(found - lumps.begin());
      if (found == lumps.end()) {
        const Picture& p = a.sprite(lump);
        if (p.index.size() != static_cast<size_t>(p.width) * p.height ||
            p.opaque.size() != p.index.size() || p.width <= 0 || p.height <= 0) {
          throw std::runtime_error("EGL renderer: sprite " + lump + " is malformed (" +
                                   std::to_string(p.width) + "x" + std::to_string(p.height) + ")");
        }
        lumps.push_back(lump);
        pictures.push_back(&p);
        patches_.push_back({atlas_rows, sprite_patch(p)});
        atlas_rows += p.width;
        atlas_width = std::max(atlas_width, p.height);
      }
      class_frames_[c].push_back({patch, f.bright});
    }
  }
  std::vector<uint8_t> atlas(static_cast<size_t>(atlas_width) * std::max(atlas_rows, 1) * 2, 0);
  for (size_t i = 0; i < pictures.size(); ++i) {
    const Picture& p = *pictures[i];
    for (int x = 0; x < p.width; ++x) {
      uint8_t* row = atlas.data() + static_cast<size_t>(patches_[i].row0 + x) * atlas_width * 2;
      for (int y = 0; y < p.height; ++y) {
        row[2 * y] = p.index[static_cast<size_t>(x) * p.height + y];
        row[2 * y + 1] = p.opaque[static_cast<size_t>(x) * p.height + y] ? 255 : 0;
      }
    }
  }
  sprites_tex_ = upload_texture(GL_RG8UI, GL_RG_INTEGER, atlas_width, std::max(atlas_rows, 1),
                                atlas.data(), "sprite atlas (RG8UI)");
}

void EglRenderer::create_wall_geometry() {
  const sim::Room& r = scenario_->room;
  const float x0 = float(r.x0), x1 = float(r.x1), y0 = float(r.y0), y1 = float(r.y1);
  const float fz = float(r.floor_z), cz = float(r.ceiling_z);
  const float h = cz - fz;
  // Doom's clockwise linedefs of the box, each facing into the room:
  // (x0,y0)->(x0,y1)->(x1,y1)->(x1,y0)->(x0,y0). u runs from the start vertex along the line,
  // v = ceiling - z (top-pegged).
  struct Line {
    float ax, ay, bx, by;
    int32_t kind;
  };
  const Line lines[] = {{x0, y0, x0, y1, kWallConstX},
                        {x0, y1, x1, y1, kWallConstY},
                        {x1, y1, x1, y0, kWallConstX},
                        {x1, y0, x0, y0, kWallConstY}};
  std::vector<WallVertex> v;
  auto quad = [&v](const WallVertex& a, const WallVertex& b, const WallVertex& c,
                   const WallVertex& d) { v.insert(v.end(), {a, b, c, a, c, d}); };
  for (const Line& l : lines) {
    const float len = std::hypot(l.bx - l.ax, l.by - l.ay);
    const WallVertex top_a{{l.ax, l.ay, cz}, {0.f, 0.f}, l.kind};
    const WallVertex top_b{{l.bx, l.by, cz}, {len, 0.f}, l.kind};
    const WallVertex bottom_b{{l.bx, l.by, fz}, {len, h}, l.kind};
    const WallVertex bottom_a{{l.ax, l.ay, fz}, {0.f, h}, l.kind};
    quad(top_a, top_b, bottom_b, bottom_a);
  }
  wall_vertices_ = static_cast<GLsizei>(v.size());

  glGenVertexArrays(1, &wall_vao_);
  glBindVertexArray(wall_vao_);
  glGenBuffers(1, &wall_vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, wall_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(WallVertex)), v.data(),
               GL_STATIC_DRAW);
  float_attribute(0, 3, sizeof(WallVertex), offsetof(WallVertex, position));
  float_attribute(1, 2, sizeof(WallVertex), offsetof(WallVertex, texcoord));
  int_attribute(2, 1, sizeof(WallVertex), offsetof(WallVertex, kind));
  // The flat pass has no vertex inputs, but core GL draws need a vertex array bound.
  glGenVertexArrays(1, &flat_vao_);
  gl_check("wall vertex buffer");
}

void EglRenderer::create_sprite_buffer() {
  // Room for every object any of the scenario's layouts can place.
  const sim::Scenario& s = *scenario_;
  for (const sim::Layout* l : {&s.easy, &s.medium, &s.hard}) {
    max_objects_ = std::max(max_objects_, static_cast<size_t>(std::max(l->object_count, 0)));
  }
  visible_.resize(max_objects_);
  sprite_vertices_.resize(std::max<size_t>(max_objects_, 1) * 6);
  glGenVertexArrays(1, &sprite_vao_);
  glBindVertexArray(sprite_vao_);
  glGenBuffers(1, &sprite_vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, sprite_vbo_);
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(sprite_vertices_.size() * sizeof(SpriteVertex)), nullptr,
               GL_DYNAMIC_DRAW);
  float_attribute(0, 2, sizeof(SpriteVertex), offsetof(SpriteVertex, corner));
  float_attribute(1, 2, sizeof(SpriteVertex), offsetof(SpriteVertex, columns));
  int_attribute(2, 4, sizeof(SpriteVertex), offsetof(SpriteVertex, patch));
  float_attribute(3, 1, sizeof(SpriteVertex), offsetof(SpriteVertex, depth));
  int_attribute(4, 3, sizeof(SpriteVertex), offsetof(SpriteVertex, rows));
  gl_check("sprite vertex buffer");
}

void EglRenderer::create_programs() {
  // Power-of-two wall textures (the common case) wrap with a mask instead of float remainders.
  const int ww = assets_->wall.width, wh = assets_->wall.height;
  const bool pow2 = (ww & (ww - 1)) == 0 && (wh & (wh - 1)) == 0;
  std::string wall_source = kWallFragmentShader;
  if (pow2) wall_source.insert(wall_source.find('\n') + 1, "#define WALL_SIZE_POW2 1\n");
  wall_program_ = gl_link_program("wall", kWallVertexShader, wall_source.c_str());
  flat_program_ = gl_link_program("flat", kFlatVertexShader, kFlatFragmentShader);
  sprite_program_ = gl_link_program("sprite", kSpriteVertexShader, kSpriteFragmentShader);

  // Texture units: 0 wall, 1 flats, 2 sprites, 3 light lookup (bound once, for good).
  const GLuint units[] = {wall_tex_, flats_tex_, sprites_tex_, shade_tex_};
  for (GLuint i = 0; i < 4; ++i) {
    glActiveTexture(GL_TEXTURE0 + i);
    glBindTexture(GL_TEXTURE_2D, units[i]);
  }
  const sim::Room& room = scenario_->room;
  for (GLuint program : {wall_program_, flat_program_, sprite_program_}) {
    const char* name = program == wall_program_   ? "wall"
                       : program == flat_program_ ? "flat"
                                                  : "sprite";
    glUseProgram(program);
    glUniform1i(gl_uniform(program, name, "u_lookup"), 3);
    if (program != sprite_program_) {  // sprites get their level per vertex
      glUniform2f(gl_uniform(program, name, "u_vis"), float(LightModel::kVisibility),
                  float(LightModel::kMaxDiminish));
    }
  }
  // Light level and fake contrast per surface kind, from lighting.h itself.
  glUseProgram(wall_program_);
  const float shades[2] = {float(light_shade(room.light_level, SurfaceKind::kWallConstantY)),
                           float(light_shade(room.light_level, SurfaceKind::kWallConstantX))};
  glUniform1fv(gl_uniform(wall_program_, "wall", "u_shade"), 2, shades);
  glUniform1i(gl_uniform(wall_program_, "wall", "u_wall"), 0);
  glUniform2f(gl_uniform(wall_program_, "wall", "u_wall_size"), float(ww), float(wh));
  wall_view_ = gl_uniform(wall_program_, "wall", "u_view");
  wall_eye_ = gl_uniform(wall_program_, "wall", "u_eye");

  glUseProgram(flat_program_);
  glUniform1f(gl_uniform(flat_program_, "flat", "u_flat_shade"),
              float(light_shade(room.light_level, SurfaceKind::kFlat)));
  glUniform1i(gl_uniform(flat_program_, "flat", "u_flats"), 1);
  flat_camera_ = gl_uniform(flat_program_, "flat", "u_flat_camera");
  flat_eye_ = gl_uniform(flat_program_, "flat", "u_eye_xy");
  flat_forward_ = gl_uniform(flat_program_, "flat", "u_forward");
  flat_planes_ = gl_uniform(flat_program_, "flat", "u_planes");

  glUseProgram(sprite_program_);
  glUniform1i(gl_uniform(sprite_program_, "sprite", "u_sprites"), 2);
  glUniform4f(gl_uniform(sprite_program_, "sprite", "u_room"), float(room.x0), float(room.x1),
              float(room.y0), float(room.y1));
  sprite_eye_xy_ = gl_uniform(sprite_program_, "sprite", "u_eye_xy");
  sprite_forward_ = gl_uniform(sprite_program_, "sprite", "u_forward");
  sprite_wall_column_ = gl_uniform(sprite_program_, "sprite", "u_wall_column");
  gl_check("program uniforms");
}

// The clip transform of a camera-relative point (r, f, u) = (right, forward, up) for `cam`:
//   clip = (a r + b f, -c u + d f, A f + B, f), a = 2 fx / W, b = 2 cx / W - 1,
//   c = 2 fy / H, d = 2 cy / H - 1,
// which puts image point (screen_x, screen_y) of camera.h at window (x, y) with y counted from
// the framebuffer's first row: the framebuffer holds the image top row first, so glReadPixels
// returns it top-down with no flip pass. Column-major, for glUniformMatrix4fv.
void view_matrix(const Camera& cam, const sim::Room& room, float m[16]) {
  const double W = cam.width, H = cam.height;
  const double a = 2 * cam.fx / W, b = 2 * cam.cx / W - 1;
  const double c = 2 * cam.fy / H, d = 2 * cam.cy / H - 1;
  const double far = 2.0 * (std::hypot(room.x1 - room.x0, room.y1 - room.y0) +
                            std::abs(room.ceiling_z - room.floor_z)) + 16.0;
  const double n = kNearPlane;
  const double A = (far + n) / (far - n), B = -2 * far * n / (far - n);
  // Relative map offset (dx, dy, dz) -> r = dx sin - dy cos, f = dx cos + dy sin, u = dz.
  const double s = cam.sin_yaw, co = cam.cos_yaw;
  const double rows[4][4] = {
      {a * s + b * co, -a * co + b * s, 0, 0},
      {d * co, d * s, -c, 0},
      {A * co, A * s, 0, B},
      {co, s, 0, 0},
  };
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 4; ++row) m[col * 4 + row] = static_cast<float>(rows[row][col]);
  }
}

// Each kind of surface is projected with its own sampling phase (camera.h).
void EglRenderer::set_view_uniforms(const Camera& cam) {
  const sim::Room& room = scenario_->room;
  const float eye[3] = {float(cam.x), float(cam.y), float(cam.z)};
  const float forward[2] = {float(cam.cos_yaw), float(cam.sin_yaw)};
  float m[16];

  const Camera wall = cam.shifted(kWallPhase);
  view_matrix(wall, room, m);
  glUseProgram(wall_program_);
  glUniformMatrix4fv(wall_view_, 1, GL_FALSE, m);
  glUniform3fv(wall_eye_, 1, eye);

  const Camera flat = cam.shifted(kFlatPhase);
  glUseProgram(flat_program_);
  glUniform4f(flat_camera_, float(flat.cx), float(flat.cy), float(1.0 / flat.fx), float(flat.fy));
  glUniform2fv(flat_eye_, 1, eye);
  glUniform2fv(flat_forward_, 1, forward);
  // A plane the eye is level with (or beyond) is seen at depth 0 (lighting.h clamps it to 1e-6).
  const double ceil_h = room.ceiling_z - cam.z, floor_h = cam.z - room.floor_z;
  const double huge = 1e30;
  glUniform4f(flat_planes_, float(ceil_h), float(floor_h),
              float(ceil_h > 0 ? 1.0 / (ceil_h * flat.fy) : huge),
              float(floor_h > 0 ? 1.0 / (floor_h * flat.fy) : huge));

  glUseProgram(sprite_program_);
  glUniform2fv(sprite_eye_xy_, 1, eye);
  glUniform2fv(sprite_forward_, 1, forward);
  glUniform2f(sprite_wall_column_, float(wall.cx), float(1.0 / wall.fx));
}

// Camera-facing sprites, placed by sprite_projection.h as in the software backend. They are
// emitted far to near and drawn in that order: nearer sprites cover farther ones as in Doom's (and
// the software backend's) painter's order; the shader clips them by the walls.
int EglRenderer::fill_sprites(const sim::EpisodeState& state, const Camera& cam) {
  if (state.objects.size() > max_objects_) {
    throw std::invalid_argument("EGL renderer: state has " + std::to_string(state.objects.size()) +
                                " objects, the scenario's layouts allow at most " +
                                std::to_string(max_objects_));
  }
  size_t n = 0;
  for (const sim::PlacedObject& o : state.objects) {
    if (o.class_index < 0 || static_cast<size_t>(o.class_index) >= class_frames_.size()) {
      throw std::out_of_range("EGL renderer: object class index " + std::to_string(o.class_index) +
                              " outside the scenario's " + std::to_string(class_frames_.size()) +
                              " classes");
    }
    const double depth = cam.forward_of(o.x, o.y);
    if (depth < kSpriteNearClip) continue;
    visible_[n++] = {depth, &o};
  }
  sort_far_to_near(visible_.data(), n);

  const sim::Room& room = scenario_->room;
  int drawn = 0;
  for (size_t i = 0; i < n; ++i) {
    const sim::PlacedObject& o = *visible_[i].object;
    const double depth = visible_[i].depth;
    const sim::ObjectClass& cls = scenario_->classes[o.class_index];
    const ClassFrame& f = class_frames_[o.class_index][animation_frame(cls, state.tic)];
    const AtlasPatch& p = patches_[f.patch];
    const SpriteProjection sp = project_sprite(cam, cam.right_of(o.x, o.y), depth, room.floor_z, p.patch);
    if (sp.empty()) continue;
    const int level = sprite_colormap(room.light_level, f.bright, depth);
    // Window coordinates -> NDC (the framebuffer holds the image top row first).
    const float l = float(2.0 * sp.i0 / width_ - 1), r = float(2.0 * sp.i1 / width_ - 1);
    const float t = float(2.0 * sp.j0 / height_ - 1), b = float(2.0 * sp.j1 / height_ - 1);
    const SpriteVertex base{{0.f, 0.f},
                            {float(sp.x_left), float(sp.texels_per_px_x)},
                            {p.row0, p.patch.width, p.patch.height, level},
                            float(depth),
                            {int32_t(sp.v_first), int32_t(sp.dv), sp.j0}};
    SpriteVertex* out = sprite_vertices_.data() + 6 * drawn;
    const float corners[6][2] = {{l, t}, {r, t}, {r, b}, {l, t}, {r, b}, {l, b}};
    for (int k = 0; k < 6; ++k) {
      out[k] = base;
      out[k].corner[0] = corners[k][0];
      out[k].corner[1] = corners[k][1];
    }
    ++drawn;
  }
  return drawn;
}

void EglRenderer::render(const sim::EpisodeState& state, uint8_t* rgb) {
  if (rgb == nullptr) throw std::invalid_argument("EGL renderer: null output buffer");
  const Camera cam = make_camera(state, *scenario_, width_, height_);
  // Stays current on this thread after the call (re-binding costs about 10 us a frame on
  // llvmpipe); a no-op when it already is.
  context_.make_current();
  const int sprites = fill_sprites(state, cam);
  set_view_uniforms(cam);

  // Walls write depth; the flat pass at the far plane fills every pixel they left (the room is
  // convex and seen from inside, so nothing else overlaps). Sprites need no depth test.
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);  // glClear honours the mask
  glClear(GL_DEPTH_BUFFER_BIT);
  glBindVertexArray(wall_vao_);
  glUseProgram(wall_program_);
  glDrawArrays(GL_TRIANGLES, 0, wall_vertices_);
  glDepthMask(GL_FALSE);
  glBindVertexArray(flat_vao_);
  glUseProgram(flat_program_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_DEPTH_TEST);
  // Sprites: painter's order far to near, clipped by the walls per column in the shader.
  if (sprites > 0) {
    glUseProgram(sprite_program_);
    glBindVertexArray(sprite_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, sprite_vbo_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(6 * sprites * sizeof(SpriteVertex)),
                    sprite_vertices_.data());
    glDrawArrays(GL_TRIANGLES, 0, 6 * sprites);
  }
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, rgb);
  gl_check("rendering a frame");
}

}  // namespace

std::unique_ptr<Renderer> make_egl_renderer(std::shared_ptr<const Assets> assets,
                                            std::shared_ptr<const sim::Scenario> scenario,
                                            int width, int height) {
  if (width < kMinSize || width > kMaxSize || height < kMinSize || height > kMaxSize) {
    throw std::invalid_argument("EGL renderer: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside [" + std::to_string(kMinSize) +
                                ", " + std::to_string(kMaxSize) + "]");
  }
  if (!assets) throw std::invalid_argument("EGL renderer: no assets");
  if (!scenario) throw std::invalid_argument("EGL renderer: no scenario");
  return std::make_unique<EglRenderer>(std::move(assets), std::move(scenario), width, height);
}

}  // namespace langground::render
