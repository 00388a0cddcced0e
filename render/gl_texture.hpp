#pragma once
// Textures and framebuffers of the passes, and moving images between cv::Mat and the GPU. Images
// keep cv::Mat's row order (row 0 = top = texture row 0 = framebuffer row 0, see pinhole_view.hpp).
#include <GLES3/gl3.h>

#include <expected>
#include <string>

#include <opencv2/core.hpp>

#include "render/gl_objects.hpp"

namespace procam::render {

struct Texture2D {
  GlTexture name;
  int width = 0, height = 0;
  GLenum internal_format = 0;
  cv::Size size() const { return {width, height}; }
};

enum class Filter { Nearest, Linear };

// Storage only (glTexStorage2D), clamped to the edge.
std::expected<Texture2D, std::string> makeTexture(cv::Size size, GLenum internal_format,
                                                  Filter filter);
// 8-bit grey, BGR or BGRA (OpenCV channel order) -> RGBA8, or SRGB8_ALPHA8 when `srgb` (sampling
// then returns linear light and filters in linear light).
std::expected<Texture2D, std::string> uploadColor(const cv::Mat& image, bool srgb,
                                                  Filter filter = Filter::Linear);
// CV_32FC1 -> R32F, CV_32FC2 -> RG32F (read with texelFetch: float textures need not filter).
std::expected<Texture2D, std::string> uploadFloat(const cv::Mat& image);
// CV_32SC1 -> R32UI (bit words, e.g. structured-light codes).
std::expected<Texture2D, std::string> uploadWords(const cv::Mat& image);

struct RenderTarget {
  GlFramebuffer fbo;
  Texture2D color;  // absent (name 0) for depth-only targets
  Texture2D depth;  // DEPTH_COMPONENT32F, sampled as the view's depth map; absent when not asked
  cv::Size size() const { return color.name ? color.size() : depth.size(); }
};

// color_format 0: depth only. Checks completeness.
std::expected<RenderTarget, std::string> makeRenderTarget(cv::Size size, GLenum color_format,
                                                          bool with_depth,
                                                          Filter filter = Filter::Linear);
// The bytes of a region of an 8-bit RGBA colour target (sRGB targets: the encoded bytes), as a
// CV_8UC4 in R, G, B, A order, rows top first.
cv::Mat readRgba(const RenderTarget& target, cv::Rect region);
cv::Mat readRgba(const RenderTarget& target);

void bindTexture(int unit, const Texture2D& texture);

// A triangle that covers the viewport, from gl_VertexID alone (no vertex buffer): the vertex
// shader of every 2D pass. GLES still needs a vertex array bound: each pass owns an empty one
// (names are per context, so none is kept in a static).
extern const char* const kFullscreenVertexShader;
void drawFullscreen(const GlVertexArray& empty_vao);

}  // namespace procam::render
