#include "render/mesh.hpp"

#include <algorithm>
#include <limits>

namespace procam::render {

std::array<glm::dvec3, 8> Mesh::boundsCorners() const {
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto& p : positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  if (positions.empty()) lo = hi = glm::dvec3(0);
  std::array<glm::dvec3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[static_cast<std::size_t>(i)] = {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y,
                                      (i & 4) ? hi.z : lo.z};
  return c;
}

void computeNormals(Mesh& mesh) {
  mesh.normals.assign(mesh.positions.size(), glm::vec3(0));
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const auto a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    // The cross product's length is twice the area: larger faces weigh more.
    const glm::vec3 n =
        glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    mesh.normals[a] += n;
    mesh.normals[b] += n;
    mesh.normals[c] += n;
  }
  for (auto& n : mesh.normals) {
    const float len = glm::length(n);
    n = len > 0 ? n / len : glm::vec3(0, 0, 1);
  }
}

std::string checkMesh(const Mesh& mesh, const std::string& what) {
  const std::size_t n = mesh.positions.size();
  if (mesh.indices.size() % 3 != 0)
    return what + ": index count " + std::to_string(mesh.indices.size()) +
           " is not a multiple of 3 (triangles expected)";
  for (std::size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] >= n)
      return what + ": face index " + std::to_string(mesh.indices[i]) + " at position " +
             std::to_string(i) + " is out of range (the mesh has " + std::to_string(n) +
             " vertices)";
  auto count = [&](std::size_t m, const char* name) -> std::string {
    if (m != 0 && m != n)
      return what + ": " + name + " has " + std::to_string(m) + " entries, expected " +
             std::to_string(n) + " (one per vertex) or none";
    return {};
  };
  if (auto e = count(mesh.normals.size(), "normals"); !e.empty()) return e;
  if (auto e = count(mesh.uvs.size(), "texture coordinates"); !e.empty()) return e;
  return count(mesh.colors.size(), "colours");
}

void appendMesh(Mesh& mesh, const Mesh& other) {
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  const std::size_t old_n = mesh.positions.size();
  auto merge = [&](auto& dst, const auto& src, auto fill) {
    if (dst.empty() && src.empty()) return;
    dst.resize(old_n, fill);
    if (src.empty())
      dst.resize(old_n + other.positions.size(), fill);
    else
      dst.insert(dst.end(), src.begin(), src.end());
  };
  merge(mesh.normals, other.normals, glm::vec3(0));
  merge(mesh.uvs, other.uvs, glm::vec2(0));
  merge(mesh.colors, other.colors, glm::vec3(1));
  mesh.positions.insert(mesh.positions.end(), other.positions.begin(), other.positions.end());
  for (auto i : other.indices) mesh.indices.push_back(base + i);
  if (mesh.texture.empty()) mesh.texture = other.texture;
}

}  // namespace procam::render
