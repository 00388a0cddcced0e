#include "render/composite_pass.hpp"

#include <cmath>

namespace procam::render {
namespace {

const char* const kFs = R"(#version 300 es
precision highp float;
uniform sampler2D ideal;        // linear light (sRGB storage), bilinear
uniform sampler2D mask;         // 16-bit alpha in two bytes, nearest
uniform sampler2D attenuation;  // gain, bilinear
uniform sampler2D inverse_lut;  // R32F, nearest
uniform sampler2D warp;         // RG32F, nearest
uniform int use_warp;
uniform int use_mask;
uniform int margin;
uniform ivec2 origin;           // viewport origin in the output target
out vec4 frag;

float alphaAt(ivec2 p) {
  vec2 b = texelFetch(mask, p, 0).rg * 255.0;
  return (b.r * 256.0 + b.g) / 65535.0;
}

// Bilinear in decoded alpha (the two bytes cannot be filtered by the hardware).
float maskAt(vec2 q) {
  ivec2 top = textureSize(mask, 0) - 1;
  vec2 f = q - floor(q);
  ivec2 p0 = ivec2(floor(q));
  ivec2 a = clamp(p0, ivec2(0), top), b = clamp(p0 + 1, ivec2(0), top);
  return mix(mix(alphaAt(a), alphaAt(ivec2(b.x, a.y)), f.x),
             mix(alphaAt(ivec2(a.x, b.y)), alphaAt(b), f.x), f.y);
}

float inverseResponse(float l) {
  int n = textureSize(inverse_lut, 0).x;
  float x = clamp(l, 0.0, 1.0) * float(n - 1);
  int i = min(int(x), n - 2);
  float t = x - float(i);
  return mix(texelFetch(inverse_lut, ivec2(i, 0), 0).r, texelFetch(inverse_lut, ivec2(i + 1, 0), 0).r, t);
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy) - origin;
  vec2 q = use_warp != 0 ? texelFetch(warp, p, 0).rg : vec2(p + margin);
  vec2 size = vec2(textureSize(ideal, 0));
  if (!(all(greaterThanEqual(q, vec2(-0.5))) && all(lessThanEqual(q, size - 0.5)))) {
    frag = vec4(0.0, 0.0, 0.0, 1.0);
    return;
  }
  vec2 uv = (q + 0.5) / size;
  vec3 light = texture(ideal, uv).rgb * texture(attenuation, uv).r;
  if (use_mask != 0) light *= maskAt(q);
  frag = vec4(inverseResponse(light.r), inverseResponse(light.g), inverseResponse(light.b), 1.0);
}
)";

}  // namespace

std::expected<CompositeInputs, std::string> CompositeInputs::make(
    cv::Size device_size, const LensWarp& warp, const ProjectorResponse& response) {
  CompositeInputs in;
  in.device_size = device_size;
  in.margin_px = warp.margin_px;
  if (!warp.identity) {
    auto w = uploadFloat(warp.map);
    if (!w) return std::unexpected(w.error());
    in.warp = std::move(*w);
  }
  // 4096 entries: the inverse of a gamma response is steep near black, where 1024 would be coarse.
  const std::vector<float> table = response.inverseTable(4096);
  auto lut = uploadFloat(
      cv::Mat(1, static_cast<int>(table.size()), CV_32F, const_cast<float*>(table.data())));
  if (!lut) return std::unexpected(lut.error());
  in.inverse_lut = std::move(*lut);
  return in;
}

std::expected<CompositePass, std::string> CompositePass::create() {
  auto p = GlProgram::build("composite", kFullscreenVertexShader, kFs);
  if (!p) return std::unexpected(p.error());
  CompositePass c;
  c.program_ = std::move(*p);
  c.vao_ = genVertexArray();
  auto w = uploadColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(255)), false);
  if (!w) return std::unexpected(w.error());
  c.white_ = std::move(*w);
  return c;
}

void CompositePass::draw(const CompositeInputs& in, const Texture2D& ideal, const Texture2D* mask,
                         const RenderTarget& out, cv::Rect viewport) const {
  glBindFramebuffer(GL_FRAMEBUFFER, out.fbo.get());
  glViewport(viewport.x, viewport.y, viewport.width, viewport.height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  program_.use();
  glUniform1i(program_.uniform("ideal"), 0);
  glUniform1i(program_.uniform("mask"), 1);
  glUniform1i(program_.uniform("attenuation"), 2);
  glUniform1i(program_.uniform("inverse_lut"), 3);
  glUniform1i(program_.uniform("warp"), 4);
  glUniform1i(program_.uniform("use_warp"), in.warp.name ? 1 : 0);
  glUniform1i(program_.uniform("use_mask"), mask != nullptr ? 1 : 0);
  glUniform1i(program_.uniform("margin"), in.margin_px);
  glUniform2i(program_.uniform("origin"), viewport.x, viewport.y);
  bindTexture(0, ideal);
  bindTexture(1, mask != nullptr ? *mask : white_);
  bindTexture(2, in.attenuation.name ? in.attenuation : white_);
  bindTexture(3, in.inverse_lut);
  bindTexture(4, in.warp.name ? in.warp : white_);
  drawFullscreen(vao_);
}

cv::Mat attenuationFromReflectance(const cv::Mat& reflectance, double floor_reflectance) {
  cv::Mat gain(reflectance.size(), CV_32F);
  for (int y = 0; y < reflectance.rows; ++y) {
    const float* r = reflectance.ptr<float>(y);
    float* g = gain.ptr<float>(y);
    for (int x = 0; x < reflectance.cols; ++x)
      g[x] = std::isfinite(r[x]) && r[x] > 0
                 ? static_cast<float>(std::min(1.0, floor_reflectance / r[x]))
                 : 1.0f;
  }
  return gain;
}

}  // namespace procam::render
