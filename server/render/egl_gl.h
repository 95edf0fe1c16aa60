// OpenGL 3.3 core entry points for the EGL backend, declared from the Khronos core header and
// resolved by glvnd's libOpenGL at link time (it dispatches to whichever vendor owns the current
// context: Mesa or NVIDIA). Plus error checks that name the failed call.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>

#include <string>

namespace langground::render {

// The GL error name for a code from glGetError(), e.g. "GL_INVALID_OPERATION (0x0502)".
std::string gl_error_string(unsigned code);

// Throws std::runtime_error("<what>: GL_... (0x...)") if glGetError() reports an error. Used after
// set-up steps and once per frame, never inside tight loops.
void gl_check(const char* what);

// Compiles and links a vertex + fragment shader pair. Throws std::runtime_error with the
// compiler's or linker's log, naming `name`.
GLuint gl_link_program(const char* name, const char* vertex_source, const char* fragment_source);

// The location of a uniform the program must have; throws naming both if it is absent.
GLint gl_uniform(GLuint program, const char* program_name, const char* uniform);

}  // namespace langground::render
