#include "render/gl_program.hpp"

#include <cstdio>
#include <vector>

namespace procam::render {
namespace {

std::expected<GlShader, std::string> compile(GLenum type, std::string_view source,
                                             std::string_view label) {
  GlShader shader(glCreateShader(type));
  const char* text = source.data();
  const auto length = static_cast<GLint>(source.size());
  glShaderSource(shader.get(), 1, &text, &length);
  glCompileShader(shader.get());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
  if (ok == GL_TRUE) return shader;
  GLint log_length = 0;
  glGetShaderiv(shader.get(), GL_INFO_LOG_LENGTH, &log_length);
  std::vector<char> log(static_cast<std::size_t>(log_length > 0 ? log_length : 1), '\0');
  glGetShaderInfoLog(shader.get(), static_cast<GLsizei>(log.size()), nullptr, log.data());
  return std::unexpected(std::string(label) + ": " + log.data());
}

}  // namespace

std::expected<GlProgram, std::string> GlProgram::build(std::string_view name,
                                                       std::string_view vertex_source,
                                                       std::string_view fragment_source) {
  auto vs = compile(GL_VERTEX_SHADER, vertex_source, std::string(name) + ": vertex shader");
  if (!vs) return std::unexpected(vs.error());
  auto fs = compile(GL_FRAGMENT_SHADER, fragment_source, std::string(name) + ": fragment shader");
  if (!fs) return std::unexpected(fs.error());
  GlProgram p;
  p.program_ = GlProgramName(glCreateProgram());
  glAttachShader(p.program_.get(), vs->get());
  glAttachShader(p.program_.get(), fs->get());
  glLinkProgram(p.program_.get());
  GLint ok = GL_FALSE;
  glGetProgramiv(p.program_.get(), GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint log_length = 0;
    glGetProgramiv(p.program_.get(), GL_INFO_LOG_LENGTH, &log_length);
    std::vector<char> log(static_cast<std::size_t>(log_length > 0 ? log_length : 1), '\0');
    glGetProgramInfoLog(p.program_.get(), static_cast<GLsizei>(log.size()), nullptr, log.data());
    return std::unexpected(std::string(name) + ": link: " + log.data());
  }
  return p;
}

GLint GlProgram::uniform(const char* name) const {
  auto it = uniforms_.find(name);
  if (it != uniforms_.end()) return it->second;
  const GLint location = glGetUniformLocation(program_.get(), name);
  uniforms_.emplace(name, location);
  return location;
}

std::string glErrors() {
  std::string out;
  for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
    if (!out.empty()) out += ", ";
    switch (e) {
      case GL_INVALID_ENUM:
        out += "GL_INVALID_ENUM";
        break;
      case GL_INVALID_VALUE:
        out += "GL_INVALID_VALUE";
        break;
      case GL_INVALID_OPERATION:
        out += "GL_INVALID_OPERATION";
        break;
      case GL_INVALID_FRAMEBUFFER_OPERATION:
        out += "GL_INVALID_FRAMEBUFFER_OPERATION";
        break;
      case GL_OUT_OF_MEMORY:
        out += "GL_OUT_OF_MEMORY";
        break;
      default: {
        char code[16];
        std::snprintf(code, sizeof code, "0x%04X", e);
        out += code;
      }
    }
  }
  return out;
}

std::expected<void, std::string> checkGl(std::string_view what) {
  const std::string errors = glErrors();
  if (errors.empty()) return {};
  return std::unexpected("GL: " + std::string(what) + ": " + errors);
}

}  // namespace procam::render
