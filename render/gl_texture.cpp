#include "render/gl_texture.hpp"

#include <opencv2/imgproc.hpp>

#include "render/gl_program.hpp"

namespace procam::render {

std::expected<Texture2D, std::string> makeTexture(cv::Size size, GLenum internal_format,
                                                  Filter filter) {
  if (size.width <= 0 || size.height <= 0)
    return std::unexpected("texture size " + std::to_string(size.width) + "x" +
                           std::to_string(size.height) + ", expected positive");
  Texture2D t;
  t.name = genTexture();
  t.width = size.width;
  t.height = size.height;
  t.internal_format = internal_format;
  // Creating a texture must not disturb the bindings a pass has set up: GL binds to whichever
  // unit is active, so a target made after a pass bound its samplers (e.g. one output per
  // projector) would silently replace the last sampler with itself (a feedback loop). Restore the
  // unit's previous binding afterwards.
  GLint previous = 0;
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &previous);
  glBindTexture(GL_TEXTURE_2D, t.name.get());
  glTexStorage2D(GL_TEXTURE_2D, 1, internal_format, size.width, size.height);
  const GLint f = filter == Filter::Linear ? GL_LINEAR : GL_NEAREST;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, f);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, f);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(previous));
  if (auto ok = checkGl("texture storage"); !ok) return std::unexpected(ok.error());
  return t;
}

namespace {

std::expected<Texture2D, std::string> upload(const cv::Mat& data, GLenum internal, GLenum format,
                                             GLenum type, Filter filter) {
  auto t = makeTexture(data.size(), internal, filter);
  if (!t) return t;
  cv::Mat c = data.isContinuous() ? data : data.clone();
  GLint previous = 0;  // as in makeTexture: leave the active unit's binding as it was
  glGetIntegerv(GL_TEXTURE_BINDING_2D, &previous);
  glBindTexture(GL_TEXTURE_2D, t->name.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, c.cols, c.rows, format, type, c.data);
  glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(previous));
  if (auto ok = checkGl("texture upload"); !ok) return std::unexpected(ok.error());
  return t;
}

}  // namespace

std::expected<Texture2D, std::string> uploadColor(const cv::Mat& image, bool srgb, Filter filter) {
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    return std::unexpected("colour texture: expected an 8-bit grey, BGR or BGRA image");
  cv::Mat rgba;
  if (image.channels() == 1)
    cv::cvtColor(image, rgba, cv::COLOR_GRAY2RGBA);
  else if (image.channels() == 3)
    cv::cvtColor(image, rgba, cv::COLOR_BGR2RGBA);
  else
    cv::cvtColor(image, rgba, cv::COLOR_BGRA2RGBA);
  return upload(rgba, srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, filter);
}

std::expected<Texture2D, std::string> uploadFloat(const cv::Mat& image) {
  if (image.type() == CV_32FC1) return upload(image, GL_R32F, GL_RED, GL_FLOAT, Filter::Nearest);
  if (image.type() == CV_32FC2) return upload(image, GL_RG32F, GL_RG, GL_FLOAT, Filter::Nearest);
  return std::unexpected("float texture: expected CV_32FC1 or CV_32FC2");
}

std::expected<Texture2D, std::string> uploadWords(const cv::Mat& image) {
  if (image.type() != CV_32SC1) return std::unexpected("word texture: expected CV_32SC1");
  return upload(image, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, Filter::Nearest);
}

std::expected<RenderTarget, std::string> makeRenderTarget(cv::Size size, GLenum color_format,
                                                          bool with_depth, Filter filter) {
  RenderTarget rt;
  rt.fbo = genFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, rt.fbo.get());
  if (color_format != 0) {
    auto c = makeTexture(size, color_format, filter);
    if (!c) return std::unexpected(c.error());
    rt.color = std::move(*c);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, rt.color.name.get(),
                           0);
  } else {
    const GLenum none = GL_NONE;
    glDrawBuffers(1, &none);
    glReadBuffer(GL_NONE);
  }
  if (with_depth) {
    auto d = makeTexture(size, GL_DEPTH_COMPONENT32F, Filter::Nearest);
    if (!d) return std::unexpected(d.error());
    rt.depth = std::move(*d);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, rt.depth.name.get(),
                           0);
  }
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return std::unexpected("framebuffer " + std::to_string(size.width) + "x" +
                           std::to_string(size.height) + " incomplete (status " +
                           std::to_string(status) + ")");
  if (auto ok = checkGl("render target"); !ok) return std::unexpected(ok.error());
  return rt;
}

cv::Mat readRgba(const RenderTarget& target, cv::Rect region) {
  cv::Mat out(region.size(), CV_8UC4);
  glBindFramebuffer(GL_FRAMEBUFFER, target.fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(region.x, region.y, region.width, region.height, GL_RGBA, GL_UNSIGNED_BYTE,
               out.data);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return out;
}

cv::Mat readRgba(const RenderTarget& target) {
  return readRgba(target, cv::Rect({0, 0}, target.size()));
}

void bindTexture(int unit, const Texture2D& texture) {
  glActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + unit));
  glBindTexture(GL_TEXTURE_2D, texture.name.get());
}

const char* const kFullscreenVertexShader = R"(#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

void drawFullscreen(const GlVertexArray& empty_vao) {
  glBindVertexArray(empty_vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace procam::render
