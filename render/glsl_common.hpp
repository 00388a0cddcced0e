#pragma once
// GLSL snippets several passes share, so the depth encoding and the visibility test are written
// once. Appended after each shader's #version line.
namespace procam::render {

// Eye-space depth and the shadow-map style visibility test: a point is seen by a view when it lies
// no further than the nearest surface that view's depth map holds there, within a small bias.
// Depth maps hold linear eye-space depth in colour (24-bit), not window depth: the same
// precision at every distance, and no dependence on how a rasterizer interpolates window depth.
inline constexpr const char* kGlslDepth = R"(
float eyeDepth(float window_depth, float near_z, float far_z) {
  float ndc = window_depth * 2.0 - 1.0;
  return 2.0 * far_z * near_z / ((far_z + near_z) - ndc * (far_z - near_z));
}
// ScenePass::drawDepth's colour: eye-space depth as 24-bit fixed point of z / far_z.
float storedDepth(sampler2D depth_map, ivec2 p, float far_z) {
  vec4 c = texelFetch(depth_map, p, 0);
  if (c.a == 0.0) return 1e30;  // no surface: nothing in the way
  vec3 b = floor(c.rgb * 255.0 + 0.5);
  return (b.r * 65536.0 + b.g * 256.0 + b.b) / 16777215.0 * far_z;
}
const float kRelativeDepthBias = 0.002;
// Whether a view sees a point at pixel position px (pixel centres at integers) and eye-space depth
// z, from the view's depth map. Slope-scaled bias, as in shadow mapping: the point may lie up to
// the depth spread of the 2x2 texels around px beyond the deepest of them (a surface seen at a
// grazing angle changes depth by that much per texel; comparing with one texel and a fixed bias
// fails on half of them: shadow acne). Only within a texel of an occluder's silhouette does the
// spread let a hidden point through.
bool seenBy(sampler2D depth_map, vec2 px, float z, float far_z) {
  ivec2 top = textureSize(depth_map, 0) - 1;
  ivec2 p0 = clamp(ivec2(floor(px)), ivec2(0), top);
  ivec2 p1 = clamp(ivec2(floor(px)) + 1, ivec2(0), top);
  float a = storedDepth(depth_map, p0, far_z);
  float b = storedDepth(depth_map, ivec2(p1.x, p0.y), far_z);
  float c = storedDepth(depth_map, ivec2(p0.x, p1.y), far_z);
  float d = storedDepth(depth_map, p1, far_z);
  float hi = max(max(a, b), max(c, d)), lo = min(min(a, b), min(c, d));
  if (hi > 1e29) return true;  // at the edge of the surface as this view sees it
  return z <= hi + (hi - lo) + hi * kRelativeDepthBias;
}
)";

}  // namespace procam::render
