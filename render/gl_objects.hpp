#pragma once
// Move-only owners of GL object names (RAII, as DESIGN.md requires for EGL/GL objects). Each
// deletes its name when it goes out of scope; the context must still be current then, which the
// renderer guarantees by owning its GL objects and being destroyed before its EglContext.
#include <GLES3/gl3.h>

#include <utility>

namespace procam::render {

template <void (*Delete)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint name) : name_(name) {}
  ~GlName() { reset(); }
  GlName(const GlName&) = delete;
  GlName& operator=(const GlName&) = delete;
  GlName(GlName&& other) noexcept : name_(std::exchange(other.name_, 0)) {}
  GlName& operator=(GlName&& other) noexcept {
    if (this != &other) {
      reset();
      name_ = std::exchange(other.name_, 0);
    }
    return *this;
  }
  GLuint get() const { return name_; }
  explicit operator bool() const { return name_ != 0; }
  void reset() {
    if (name_ != 0) Delete(name_);
    name_ = 0;
  }

 private:
  GLuint name_ = 0;
};

namespace detail {
inline void deleteTexture(GLuint n) {
  glDeleteTextures(1, &n);
}
inline void deleteBuffer(GLuint n) {
  glDeleteBuffers(1, &n);
}
inline void deleteFramebuffer(GLuint n) {
  glDeleteFramebuffers(1, &n);
}
inline void deleteRenderbuffer(GLuint n) {
  glDeleteRenderbuffers(1, &n);
}
inline void deleteVertexArray(GLuint n) {
  glDeleteVertexArrays(1, &n);
}
inline void deleteProgram(GLuint n) {
  glDeleteProgram(n);
}
inline void deleteShader(GLuint n) {
  glDeleteShader(n);
}
}  // namespace detail

using GlTexture = GlName<detail::deleteTexture>;
using GlBuffer = GlName<detail::deleteBuffer>;
using GlFramebuffer = GlName<detail::deleteFramebuffer>;
using GlRenderbuffer = GlName<detail::deleteRenderbuffer>;
using GlVertexArray = GlName<detail::deleteVertexArray>;
using GlProgramName = GlName<detail::deleteProgram>;
using GlShader = GlName<detail::deleteShader>;

inline GlTexture genTexture() {
  GLuint n = 0;
  glGenTextures(1, &n);
  return GlTexture(n);
}
inline GlBuffer genBuffer() {
  GLuint n = 0;
  glGenBuffers(1, &n);
  return GlBuffer(n);
}
inline GlFramebuffer genFramebuffer() {
  GLuint n = 0;
  glGenFramebuffers(1, &n);
  return GlFramebuffer(n);
}
inline GlRenderbuffer genRenderbuffer() {
  GLuint n = 0;
  glGenRenderbuffers(1, &n);
  return GlRenderbuffer(n);
}
inline GlVertexArray genVertexArray() {
  GLuint n = 0;
  glGenVertexArrays(1, &n);
  return GlVertexArray(n);
}

}  // namespace procam::render
