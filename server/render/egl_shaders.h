// GLSL 3.30 core sources of the EGL backend. Every texture is read with texelFetch (exact nearest
// texels, no filtering, no mipmaps). Pictures are palette-indexed R8UI textures; colour comes from
// Doom's lookup palette[colormap[level][index]] (one fetch from a table of it) with the colormap
// level computed per fragment by lighting.h's formula. Each kind of surface is projected with its
// own sampling phase from camera.h, exactly as the software backend samples it.
#pragma once

namespace langground::render {

// Walls. Vertex inputs: position (map units), texture coordinate in texels (u along the wall from
// its start vertex, v down from the ceiling), kind (0 wall of constant y, 1 of constant x).
extern const char* const kWallVertexShader;
extern const char* const kWallFragmentShader;

// Floor and ceiling: a full-screen pass (no vertex inputs) that ray-casts each pixel from its
// image position, drawn where the walls left the depth buffer clear.
extern const char* const kFlatVertexShader;
extern const char* const kFlatFragmentShader;

// Camera-facing sprites, as screen-aligned rectangles. Vertex inputs: corner (normalised device
// coordinates), column mapping (left edge x, texels per pixel x), per-sprite (atlas row of
// column 0, width, height, colormap level), view depth, and row mapping (16.16 v of the first
// row, v step per row, first row).
extern const char* const kSpriteVertexShader;
extern const char* const kSpriteFragmentShader;

}  // namespace langground::render
