#pragma once
// A linked GLSL ES 3.00 program with its uniform locations looked up once by name.
#include <GLES3/gl3.h>

#include <expected>
#include <string>
#include <string_view>
#include <unordered_map>

#include "render/gl_objects.hpp"

namespace procam::render {

class GlProgram {
 public:
  // `name` labels compile and link errors ("pass2: fragment shader: 0:12: ...").
  static std::expected<GlProgram, std::string> build(std::string_view name,
                                                     std::string_view vertex_source,
                                                     std::string_view fragment_source);
  GlProgram() = default;

  void use() const { glUseProgram(program_.get()); }
  // -1 for a uniform the compiler removed; glUniform* ignores -1, so callers need not check.
  GLint uniform(const char* name) const;
  GLuint get() const { return program_.get(); }

 private:
  GlProgramName program_;
  mutable std::unordered_map<std::string, GLint> uniforms_;
};

// The GL error flags raised since the last call, named ("GL_INVALID_OPERATION"), or empty.
std::string glErrors();
// Fails with `what` and the error names when a GL error is pending.
std::expected<void, std::string> checkGl(std::string_view what);

}  // namespace procam::render
