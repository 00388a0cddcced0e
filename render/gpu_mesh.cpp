#include "render/gpu_mesh.hpp"

#include <vector>

#include "render/gl_program.hpp"

namespace procam::render {

std::expected<GpuMesh, std::string> GpuMesh::upload(const Mesh& mesh) {
  if (auto e = checkMesh(mesh, "mesh"); !e.empty()) return std::unexpected(e);
  constexpr int kFloats = 11;
  std::vector<float> data(mesh.positions.size() * kFloats);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    float* d = &data[i * kFloats];
    const glm::vec3 n = mesh.normals.empty() ? glm::vec3(0, 0, 1) : mesh.normals[i];
    const glm::vec2 t = mesh.uvs.empty() ? glm::vec2(0) : mesh.uvs[i];
    const glm::vec3 c = mesh.colors.empty() ? glm::vec3(1) : mesh.colors[i];
    const float v[kFloats] = {mesh.positions[i].x,
                              mesh.positions[i].y,
                              mesh.positions[i].z,
                              n.x,
                              n.y,
                              n.z,
                              t.x,
                              t.y,
                              c.x,
                              c.y,
                              c.z};
    std::copy(v, v + kFloats, d);
  }
  GpuMesh g;
  g.vao_ = genVertexArray();
  g.vertices_ = genBuffer();
  g.indices_ = genBuffer();
  glBindVertexArray(g.vao_.get());
  glBindBuffer(GL_ARRAY_BUFFER, g.vertices_.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(),
               GL_STATIC_DRAW);
  const GLsizei stride = kFloats * sizeof(float);
  auto attrib = [&](GLuint loc, int n, int offset) {
    glEnableVertexAttribArray(loc);
    glVertexAttribPointer(loc, n, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(static_cast<std::uintptr_t>(offset * 4)));
  };
  attrib(kAttribPosition, 3, 0);
  attrib(kAttribNormal, 3, 3);
  attrib(kAttribUv, 2, 6);
  attrib(kAttribColor, 3, 8);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.indices_.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
               mesh.indices.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  g.index_count_ = static_cast<GLsizei>(mesh.indices.size());
  g.bounds_ = mesh.boundsCorners();
  g.textured_ = !mesh.texture.empty() && !mesh.uvs.empty();
  auto tex =
      uploadColor(g.textured_ ? mesh.texture : cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(255)), true);
  if (!tex) return std::unexpected(tex.error());
  g.texture_ = std::move(*tex);
  if (auto ok = checkGl("mesh upload"); !ok) return std::unexpected(ok.error());
  return g;
}

void GpuMesh::draw() const {
  glBindVertexArray(vao_.get());
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

}  // namespace procam::render
