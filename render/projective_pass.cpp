#include "render/projective_pass.hpp"

#include <glm/gtc/type_ptr.hpp>

#include "render/glsl_common.hpp"

namespace procam::render {
namespace {

const char* const kVs = R"(#version 300 es
layout(location = 0) in vec3 position;
uniform mat4 clip_from_world;
uniform mat4 eye_clip_from_world;
out vec4 v_eye_clip;
void main() {
  v_eye_clip = eye_clip_from_world * vec4(position, 1.0);
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";

const char* const kFsHead = R"(#version 300 es
precision highp float;
)";

const char* const kFsBody = R"(
in vec4 v_eye_clip;
uniform sampler2D desired;
uniform sampler2D eye_depth;  // ScenePass::drawDepth colour from the eye
uniform float eye_near;
uniform float eye_far;
out vec4 frag;
void main() {
  // Projective texture lookup: homogeneous eye clip coordinates interpolate linearly across the
  // projector's triangles; the division here gives the perspective-correct eye image position.
  if (v_eye_clip.w <= 0.0) { frag = vec4(0.0); return; }
  vec3 ndc = v_eye_clip.xyz / v_eye_clip.w;
  if (any(greaterThan(abs(ndc.xy), vec2(1.0)))) { frag = vec4(0.0); return; }
  vec2 uv = ndc.xy * 0.5 + 0.5;
  vec2 px = uv * vec2(textureSize(eye_depth, 0)) - 0.5;
  if (!seenBy(eye_depth, px, v_eye_clip.w, eye_far)) {
    frag = vec4(0.0);
    return;
  }
  frag = vec4(texture(desired, uv).rgb, 1.0);
}
)";

}  // namespace

std::expected<ProjectivePass, std::string> ProjectivePass::create() {
  const std::string fs = std::string(kFsHead) + kGlslDepth + kFsBody;
  auto p = GlProgram::build("pass2 projective texture", kVs, fs);
  if (!p) return std::unexpected(p.error());
  ProjectivePass pass;
  pass.program_ = std::move(*p);
  return pass;
}

void ProjectivePass::draw(const GpuMesh& surface, const PinholeView& projector,
                          const PinholeView& eye, const Texture2D& desired,
                          const Texture2D& eye_depth, const RenderTarget& target) const {
  glBindFramebuffer(GL_FRAMEBUFFER, target.fbo.get());
  glViewport(0, 0, projector.width, projector.height);
  glClearColor(0, 0, 0, 0);
  glClearDepthf(1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  program_.use();
  const glm::mat4 clip(projector.clipFromWorld());
  const glm::mat4 eye_clip(eye.clipFromWorld());
  glUniformMatrix4fv(program_.uniform("clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
  glUniformMatrix4fv(program_.uniform("eye_clip_from_world"), 1, GL_FALSE,
                     glm::value_ptr(eye_clip));
  glUniform1f(program_.uniform("eye_near"), static_cast<float>(eye.near_z));
  glUniform1f(program_.uniform("eye_far"), static_cast<float>(eye.far_z));
  glUniform1i(program_.uniform("desired"), 0);
  glUniform1i(program_.uniform("eye_depth"), 1);
  bindTexture(0, desired);
  bindTexture(1, eye_depth);
  surface.draw();
  glDisable(GL_DEPTH_TEST);
}

}  // namespace procam::render
