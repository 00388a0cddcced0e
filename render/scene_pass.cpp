#include "render/scene_pass.hpp"

#include <cmath>
#include <limits>

#include <glm/gtc/type_ptr.hpp>

namespace procam::render {
namespace {

const char* const kSceneVs = R"(#version 300 es
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec3 color;
uniform mat4 clip_from_world;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_color;
void main() {
  v_world = position;
  v_normal = normal;
  v_uv = uv;
  v_color = color;
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";

const char* const kSceneFs = R"(#version 300 es
precision highp float;
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_color;
uniform sampler2D albedo;  // sRGB texture: sampled in linear light
uniform vec3 eye;
uniform int lit;
uniform float ambient;
out vec4 frag;
void main() {
  vec3 c = texture(albedo, v_uv).rgb * v_color;
  if (lit != 0) {
    float len = length(v_normal);
    float d = len > 0.0 ? abs(dot(v_normal / len, normalize(eye - v_world))) : 1.0;
    c *= ambient + (1.0 - ambient) * d;
  }
  frag = vec4(c, 1.0);  // the sRGB target encodes
}
)";

const char* const kDepthVs = R"(#version 300 es
layout(location = 0) in vec3 position;
uniform mat4 clip_from_world;
uniform mat4 device_from_world;
out float v_z;
void main() {
  v_z = (device_from_world * vec4(position, 1.0)).z;
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";

const char* const kDepthFs = R"(#version 300 es
precision highp float;
in float v_z;
uniform float far_z;
out vec4 frag;
void main() {
  // 24-bit fixed point of z / far in three bytes, most significant first.
  float f = clamp(v_z / far_z, 0.0, 1.0) * 16777215.0;
  float hi = floor(f / 65536.0);
  float mid = floor((f - hi * 65536.0) / 256.0);
  float lo = floor(f - hi * 65536.0 - mid * 256.0);
  frag = vec4(hi, mid, lo, 255.0) / 255.0;
}
)";

glm::mat4 f32(const glm::dmat4& m) {
  return glm::mat4(m);
}

}  // namespace

std::expected<ScenePass, std::string> ScenePass::create() {
  ScenePass p;
  auto s = GlProgram::build("pass1 scene", kSceneVs, kSceneFs);
  if (!s) return std::unexpected(s.error());
  auto d = GlProgram::build("surface depth", kDepthVs, kDepthFs);
  if (!d) return std::unexpected(d.error());
  p.scene_ = std::move(*s);
  p.depth_ = std::move(*d);
  return p;
}

void ScenePass::drawScene(const GpuMesh& scene, const PinholeView& view,
                          const SceneShading& shading, const RenderTarget& target,
                          cv::Rect viewport) const {
  glBindFramebuffer(GL_FRAMEBUFFER, target.fbo.get());
  glViewport(viewport.x, viewport.y, viewport.width, viewport.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(viewport.x, viewport.y, viewport.width, viewport.height);
  // Clear values are written as given; the sRGB target does not encode them, so encode here.
  auto encode = [](float l) {
    return l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1 / 2.4f) - 0.055f;
  };
  glClearColor(encode(shading.background.r), encode(shading.background.g),
               encode(shading.background.b), 0);
  glClearDepthf(1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  scene_.use();
  const glm::mat4 clip = f32(view.clipFromWorld());
  glUniformMatrix4fv(scene_.uniform("clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
  const glm::vec3 eye(view.centreInWorld());
  glUniform3fv(scene_.uniform("eye"), 1, glm::value_ptr(eye));
  glUniform1i(scene_.uniform("lit"), shading.lit ? 1 : 0);
  glUniform1f(scene_.uniform("ambient"), shading.ambient);
  glUniform1i(scene_.uniform("albedo"), 0);
  bindTexture(0, scene.texture());
  scene.draw();
  glDisable(GL_DEPTH_TEST);
}

void ScenePass::drawDepth(const GpuMesh& mesh, const PinholeView& view,
                          const RenderTarget& target) const {
  glBindFramebuffer(GL_FRAMEBUFFER, target.fbo.get());
  glViewport(0, 0, view.width, view.height);
  glClearColor(0, 0, 0, 0);
  glClearDepthf(1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  depth_.use();
  const glm::mat4 clip = f32(view.clipFromWorld());
  const glm::mat4 device = f32(view.world_to_device);
  glUniformMatrix4fv(depth_.uniform("clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
  glUniformMatrix4fv(depth_.uniform("device_from_world"), 1, GL_FALSE, glm::value_ptr(device));
  glUniform1f(depth_.uniform("far_z"), static_cast<float>(view.far_z));
  mesh.draw();
  glDisable(GL_DEPTH_TEST);
}

cv::Mat decodeDepth(const cv::Mat& rgba, double far_z) {
  cv::Mat z(rgba.size(), CV_32F);
  for (int y = 0; y < rgba.rows; ++y) {
    const auto* s = rgba.ptr<cv::Vec4b>(y);
    auto* d = z.ptr<float>(y);
    for (int x = 0; x < rgba.cols; ++x) {
      if (s[x][3] == 0) {
        d[x] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const double f = s[x][0] * 65536.0 + s[x][1] * 256.0 + s[x][2];
      d[x] = static_cast<float>(f / 16777215.0 * far_z);
    }
  }
  return z;
}

}  // namespace procam::render
