#include "server/render/egl_gl.h"

#include <cstdio>
#include <stdexcept>

namespace langground::render {

std::string gl_error_string(unsigned code) {
  const char* name = "unknown GL error";
  switch (code) {
    case GL_NO_ERROR: name = "GL_NO_ERROR"; break;
    case GL_INVALID_ENUM: name = "GL_INVALID_ENUM"; break;
    case GL_INVALID_VALUE: name = "GL_INVALID_VALUE"; break;
    case GL_INVALID_OPERATION: name = "GL_INVALID_OPERATION"; break;
    case GL_INVALID_FRAMEBUFFER_OPERATION: name = "GL_INVALID_FRAMEBUFFER_OPERATION"; break;
    case GL_OUT_OF_MEMORY: name = "GL_OUT_OF_MEMORY"; break;
    default: break;
  }
  char buf[80];
  std::snprintf(buf, sizeof buf, "%s (0x%04X)", name, code);
  return buf;
}

void gl_check(const char* what) {
  const GLenum code = glGetError();
  if (code == GL_NO_ERROR) return;
  // Drain the queue so the next check reports only its own errors.
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }
  throw std::runtime_error(std::string("GL: ") + what + " failed: " + gl_error_string(code));
}

namespace {

GLuint compile(const char* name, GLenum stage, const char* source) {
  const GLuint shader = glCreateShader(stage);
  if (shader == 0) gl_check("glCreateShader");
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[4096] = {0};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("GL: compiling the ") +
                             (stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                             " shader of program '" + name + "' failed:\n" + log);
  }
  return shader;
}

}  // namespace

GLuint gl_link_program(const char* name, const char* vertex_source, const char* fragment_source) {
  const GLuint vs = compile(name, GL_VERTEX_SHADER, vertex_source);
  GLuint fs = 0;
  try {
    fs = compile(name, GL_FRAGMENT_SHADER, fragment_source);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);  // flagged; freed with the program
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[4096] = {0};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw std::runtime_error(std::string("GL: linking program '") + name + "' failed:\n" + log);
  }
  gl_check(name);
  return program;
}

GLint gl_uniform(GLuint program, const char* program_name, const char* uniform) {
  const GLint location = glGetUniformLocation(program, uniform);
  if (location < 0) {
    throw std::runtime_error(std::string("GL: program '") + program_name + "' has no uniform '" +
                             uniform + "'");
  }
  return location;
}

}  // namespace langground::render
