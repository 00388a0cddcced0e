#pragma once
// A Mesh in GPU buffers: one interleaved vertex buffer (position, normal, uv, colour at attribute
// locations 0-3, the same for every mesh shader) and a 32-bit index buffer, with its texture
// (sRGB) or a white 1x1 one.
#include <expected>
#include <string>

#include "render/gl_texture.hpp"
#include "render/mesh.hpp"

namespace procam::render {

inline constexpr GLuint kAttribPosition = 0;
inline constexpr GLuint kAttribNormal = 1;
inline constexpr GLuint kAttribUv = 2;
inline constexpr GLuint kAttribColor = 3;

class GpuMesh {
 public:
  static std::expected<GpuMesh, std::string> upload(const Mesh& mesh);
  GpuMesh() = default;

  void draw() const;
  const Texture2D& texture() const { return texture_; }
  bool textured() const { return textured_; }
  std::size_t triangleCount() const { return static_cast<std::size_t>(index_count_ / 3); }
  // Bounding-box corners in world coordinates (depth ranges of the views that draw it).
  const std::array<glm::dvec3, 8>& bounds() const { return bounds_; }

 private:
  GlVertexArray vao_;
  GlBuffer vertices_, indices_;
  GLsizei index_count_ = 0;
  Texture2D texture_;
  bool textured_ = false;
  std::array<glm::dvec3, 8> bounds_{};
};

}  // namespace procam::render
