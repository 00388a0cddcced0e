// PLY through vision/ply_io (one PLY parser in the project): the renderer's Mesh is converted to
// and from vision's cloud and triangle types. vision's format carries positions, normals,
// reflectance and faces; reflectance becomes a grey vertex colour on reading (the surface model's
// albedo) and vertex colours are written back as reflectance (their Rec. 709 luminance).
// Texture coordinates are not part of vision's PLY vocabulary: textured scenes come as OBJ or glTF.
#include <algorithm>

#include "render/mesh_io.hpp"
#include "vision/ply_io.hpp"

namespace procam::render {

std::expected<Mesh, std::string> loadPly(const std::filesystem::path& path) {
  auto content = vision::readPly(path);
  if (!content) return std::unexpected(content.error());
  const vision::PointCloud& cloud = content->cloud;
  Mesh mesh;
  mesh.positions.reserve(cloud.size());
  for (const cv::Vec3f& p : cloud.points) mesh.positions.emplace_back(p[0], p[1], p[2]);
  if (cloud.hasNormals())
    for (const cv::Vec3f& n : cloud.normals) mesh.normals.emplace_back(n[0], n[1], n[2]);
  if (cloud.hasReflectance())
    for (float r : cloud.reflectance) {
      const float g = std::clamp(r, 0.0f, 1.0f);
      mesh.colors.emplace_back(g, g, g);
    }
  mesh.indices.reserve(content->faces.size() * 3);
  for (const cv::Vec3i& f : content->faces)
    for (int k = 0; k < 3; ++k) mesh.indices.push_back(static_cast<std::uint32_t>(f[k]));
  if (mesh.positions.empty()) return std::unexpected(path.string() + ": no vertices");
  if (auto e = checkMesh(mesh, path.string()); !e.empty()) return std::unexpected(e);
  return mesh;
}

std::expected<void, std::string> writePly(const std::filesystem::path& path, const Mesh& mesh) {
  if (auto e = checkMesh(mesh, path.string()); !e.empty()) return std::unexpected(e);
  vision::TriangleMesh out;
  out.vertices.reserve(mesh.positions.size());
  for (const glm::vec3& p : mesh.positions) out.vertices.emplace_back(p.x, p.y, p.z);
  for (const glm::vec3& c : mesh.colors)
    out.reflectance.push_back(0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b);
  out.faces.reserve(mesh.triangleCount());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
    out.faces.emplace_back(static_cast<int>(mesh.indices[3 * t]),
                           static_cast<int>(mesh.indices[3 * t + 1]),
                           static_cast<int>(mesh.indices[3 * t + 2]));
  return vision::writeMeshPly(path, out);
}

}  // namespace procam::render
