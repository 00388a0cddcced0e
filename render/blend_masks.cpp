#include "render/blend_masks.hpp"

#include <cmath>
#include <limits>

#include <glm/gtc/type_ptr.hpp>
#include <opencv2/imgproc.hpp>

#include "render/glsl_common.hpp"

namespace procam::render {
namespace {

const char* const kVs = R"(#version 300 es
layout(location = 0) in vec3 position;
uniform mat4 clip_from_world;
out vec3 v_world;
void main() {
  v_world = position;
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";

const char* const kBlendFsHead = R"(#version 300 es
precision highp float;
in vec3 v_world;
uniform int self_index;
out vec4 frag;
)";

// Weight of one projector at this surface point: 0 outside its image or where it does not see
// the point, else its edge weight interpolated bilinearly at the point's position in its image.
const char* const kFsWeight = R"(
float weightAt(sampler2D w, sampler2D d, mat4 clip, vec2 size, float near_z, float far_z,
               bool self) {
  vec4 c = clip * vec4(v_world, 1.0);
  if (c.w <= 0.0) return 0.0;
  vec3 ndc = c.xyz / c.w;
  vec2 px = (ndc.xy * 0.5 + 0.5) * size - 0.5;
  if (any(lessThan(px, vec2(-0.5))) || any(greaterThan(px, size - 0.5))) return 0.0;
  ivec2 top = ivec2(size) - 1;
  if (!self && !seenBy(d, px, c.w, far_z)) return 0.0;
  vec2 f = px - floor(px);
  ivec2 p0 = ivec2(floor(px));
  ivec2 a = clamp(p0, ivec2(0), top), b = clamp(p0 + 1, ivec2(0), top);
  float w00 = texelFetch(w, a, 0).r, w10 = texelFetch(w, ivec2(b.x, a.y), 0).r;
  float w01 = texelFetch(w, ivec2(a.x, b.y), 0).r, w11 = texelFetch(w, b, 0).r;
  return mix(mix(w00, w10, f.x), mix(w01, w11, f.x), f.y);
}
)";

std::string generateFragment(int n) {
  std::string s = std::string(kBlendFsHead) + kGlslDepth;
  for (int j = 0; j < n; ++j) {
    const std::string k = std::to_string(j);
    s += "uniform sampler2D weight" + k + ";\nuniform sampler2D depth" + k +
         ";\nuniform mat4 clip" + k + ";\nuniform vec2 size" + k + ";\nuniform float near" + k +
         ";\nuniform float far" + k + ";\n";
  }
  s += kFsWeight;
  s += "void main() {\n  float total = 0.0, own = 0.0;\n";
  for (int j = 0; j < n; ++j) {
    const std::string k = std::to_string(j);
    s += "  {\n    float w = weightAt(weight" + k + ", depth" + k + ", clip" + k + ", size" + k +
         ", near" + k + ", far" + k + ", self_index == " + k +
         ");\n    total += w;\n    if (self_index == " + k + ") own = w;\n  }\n";
  }
  // 16-bit fixed point in two bytes (RGBA8 targets are renderable everywhere; 8 bits would not
  // keep three overlapping alphas summing to one within 1/255).
  s += R"(  float alpha = total > 0.0 ? own / total : 0.0;
  float v = floor(clamp(alpha, 0.0, 1.0) * 65535.0 + 0.5);
  float hi = floor(v / 256.0);
  frag = vec4(hi, v - hi * 256.0, 0.0, 255.0) / 255.0;
}
)";
  return s;
}

}  // namespace

namespace {

// Whether the depth step from pixel p (depth z0) to its neighbour q (z1 > z0, farther) is an
// occlusion edge rather than the surface continuing. zb is the depth one pixel before p, za one
// pixel after q (NaN where there is no surface). Along an image row or column a piecewise planar
// surface's depth is piecewise linear (exactly, at pixel centres), so the surface continues from
// p to q when the step continues the slope on either side (p and q on one face), or when the
// lines through both sides meet between p and q (a crease: the faces share the edge, as the
// board's foot and the desk or the desk and the wall do). A crease can have any slope change;
// comparing the step with the other side's step alone (as a first version did) took creases
// seen at a glancing angle for edges and left dark spots along them. Anything else is a jump in
// depth: q is behind an occluder's silhouette.
bool occlusionStep(float zb, float z0, float z1, float za, float tol) {
  const float step = z1 - z0;
  if (step <= tol) return false;
  const bool has_b = std::isfinite(zb), has_a = std::isfinite(za);
  const float s_b = has_b ? z0 - zb : 0.0f, s_a = has_a ? za - z1 : 0.0f;
  if (has_b && std::abs(step - s_b) <= tol) return false;
  if (has_a && std::abs(step - s_a) <= tol) return false;
  if (!has_b || !has_a) return true;  // one pixel of surface beside a jump: no slope to trust
  // Lines z0 + s_b * t and z1 + s_a * (t - 1) meet at t = (step - s_a) / (s_b - s_a); a crease
  // between the two pixel centres has t in [0, 1]. (Two faces whose slopes differ much more than
  // the gap between them can still pass for a crease: such a jump is missed.)
  if (std::abs(s_b - s_a) > 1e-12f) {
    const float t = (step - s_a) / (s_b - s_a);
    if (t >= 0.0f && t <= 1.0f) return false;
  }
  return true;
}

}  // namespace

cv::Mat footprintWeights(const cv::Mat& depth, const BlendOptions& options) {
  // Inside = surface here and not just behind an occluder; padded with a ring of "outside" so the
  // image border is an edge too. Only the far side of a jump is marked: the occluder's own
  // surface continues up to its silhouette, the surface behind it is where the light stops.
  cv::Mat inside(depth.rows + 2, depth.cols + 2, CV_8U, cv::Scalar(0));
  const float jump = static_cast<float>(options.depth_jump);
  auto z_at = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows)
      return std::numeric_limits<float>::quiet_NaN();
    return depth.at<float>(y, x);
  };
  for (int y = 0; y < depth.rows; ++y) {
    const float* row = depth.ptr<float>(y);
    auto* out = inside.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < depth.cols; ++x) {
      const float z = row[x];
      if (!std::isfinite(z)) continue;
      bool edge = false;
      const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4 && !edge; ++k) {
        // Neighbour n nearer than this pixel: is this pixel behind n's silhouette?
        const float zn = z_at(x + dx[k], y + dy[k]);
        if (!std::isfinite(zn) || zn >= z) continue;
        edge = occlusionStep(z_at(x + 2 * dx[k], y + 2 * dy[k]), zn, z, z_at(x - dx[k], y - dy[k]),
                             jump * z);
      }
      out[x] = edge ? 0 : 255;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(inside, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat w = dist(cv::Rect(1, 1, depth.cols, depth.rows)) * (1.0 / options.ramp_px);
  cv::min(w, 1.0, w);
  return w.clone();
}

cv::Mat decodeAlpha16(const cv::Mat& rgba) {
  cv::Mat a(rgba.size(), CV_16U);
  for (int y = 0; y < rgba.rows; ++y) {
    const auto* s = rgba.ptr<cv::Vec4b>(y);
    auto* d = a.ptr<std::uint16_t>(y);
    for (int x = 0; x < rgba.cols; ++x) d[x] = static_cast<std::uint16_t>(s[x][0] * 256 + s[x][1]);
  }
  return a;
}

std::expected<BlendMaskBuilder, std::string> BlendMaskBuilder::create(int projectors) {
  if (projectors < 1 || projectors > 8)
    return std::unexpected("blend: " + std::to_string(projectors) +
                           " projectors, expected 1 to 8 (two samplers each, 16 units)");
  auto p = GlProgram::build("blend normalisation", kVs, generateFragment(projectors));
  if (!p) return std::unexpected(p.error());
  BlendMaskBuilder b;
  b.projectors_ = projectors;
  b.program_ = std::move(*p);
  return b;
}

std::expected<std::vector<BlendMask>, std::string> BlendMaskBuilder::compute(
    const ScenePass& depth_pass, const GpuMesh& surface, const std::vector<PinholeView>& views,
    const BlendOptions& options) const {
  if (static_cast<int>(views.size()) != projectors_)
    return std::unexpected("blend: " + std::to_string(views.size()) + " views for a builder of " +
                           std::to_string(projectors_) + " projectors");
  std::vector<BlendMask> masks(views.size());
  std::vector<Texture2D> weights;
  for (std::size_t i = 0; i < views.size(); ++i) {
    auto fp = makeRenderTarget(views[i].size(), GL_RGBA8, true, Filter::Nearest);
    if (!fp) return std::unexpected(fp.error());
    masks[i].footprint = std::move(*fp);
    depth_pass.drawDepth(surface, views[i], masks[i].footprint);
    const cv::Mat z = decodeDepth(readRgba(masks[i].footprint), views[i].far_z);
    masks[i].weight = footprintWeights(z, options);
    auto w = uploadFloat(masks[i].weight);
    if (!w) return std::unexpected(w.error());
    weights.push_back(std::move(*w));
  }
  // Every output target exists before any sampler is bound: the normalisation pass reads all
  // projectors' depth maps while writing each alpha target, and nothing may rebind a texture
  // unit in between (a new target's texture on a sampler's unit would be read while written).
  for (std::size_t i = 0; i < views.size(); ++i) {
    auto t = makeRenderTarget(views[i].size(), GL_RGBA8, true, Filter::Nearest);
    if (!t) return std::unexpected(t.error());
    masks[i].alpha_target = std::move(*t);
  }
  program_.use();
  for (std::size_t j = 0; j < views.size(); ++j) {
    const std::string k = std::to_string(j);
    const int unit = static_cast<int>(2 * j);
    glUniform1i(program_.uniform(("weight" + k).c_str()), unit);
    glUniform1i(program_.uniform(("depth" + k).c_str()), unit + 1);
    bindTexture(unit, weights[j]);
    bindTexture(unit + 1, masks[j].footprint.color);
    const glm::mat4 clip(views[j].clipFromWorld());
    glUniformMatrix4fv(program_.uniform(("clip" + k).c_str()), 1, GL_FALSE, glm::value_ptr(clip));
    glUniform2f(program_.uniform(("size" + k).c_str()), static_cast<float>(views[j].width),
                static_cast<float>(views[j].height));
    glUniform1f(program_.uniform(("near" + k).c_str()), static_cast<float>(views[j].near_z));
    glUniform1f(program_.uniform(("far" + k).c_str()), static_cast<float>(views[j].far_z));
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    glBindFramebuffer(GL_FRAMEBUFFER, masks[i].alpha_target.fbo.get());
    glViewport(0, 0, views[i].width, views[i].height);
    glClearColor(0, 0, 0, 0);
    glClearDepthf(1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
    program_.use();
    glUniform1i(program_.uniform("self_index"), static_cast<int>(i));
    const glm::mat4 clip(views[i].clipFromWorld());
    glUniformMatrix4fv(program_.uniform("clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
    surface.draw();
    glDisable(GL_DEPTH_TEST);
    cv::Mat a16 = decodeAlpha16(readRgba(masks[i].alpha_target));
    a16.convertTo(masks[i].alpha, CV_32F, 1.0 / 65535.0);
  }
  if (auto ok = checkGl("blend masks"); !ok) return std::unexpected(ok.error());
  return masks;
}

}  // namespace procam::render
