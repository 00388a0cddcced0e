#pragma once
// A triangle mesh as the renderer consumes it: the display surface (from triangulation, binary
// PLY) and pass-1 scenes (OBJ/PLY with one texture). Indices are triangles, three per face.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

namespace procam::render {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty or one per position
  std::vector<glm::vec2> uvs;      // empty or one per position; v = 0 at the image's top row
  std::vector<glm::vec3> colors;   // empty or one per position, linear 0..1
  std::vector<std::uint32_t> indices;
  cv::Mat texture;  // 8-bit BGR or BGRA (OpenCV order), sRGB-encoded; empty: no texture

  std::size_t triangleCount() const { return indices.size() / 3; }
  // Corners of the axis-aligned bounding box (for depth ranges).
  std::array<glm::dvec3, 8> boundsCorners() const;
};

// Area-weighted vertex normals (for scenes without normals; the surface needs none).
void computeNormals(Mesh& mesh);
// Indices within range, attribute arrays of matching length. `what` names the source.
std::string checkMesh(const Mesh& mesh, const std::string& what);
// Appends `other` (attributes it lacks are filled: normal 0, uv 0, colour white); textures are not
// merged, the first one stays.
void appendMesh(Mesh& mesh, const Mesh& other);

}  // namespace procam::render
