// Wavefront OBJ reader: v, vt, vn and f (polygons as fans, 1-based or negative indices, v, v/t,
// v//n, v/t/n), mtllib/usemtl for a material's Kd colour and the first map_Kd texture found.
// Every distinct (v, vt, vn) triple becomes one vertex, since GL has one index per vertex.
#include <algorithm>
#include <cctype>
#include <map>
#include <sstream>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/mesh_io.hpp"
#include "vision/image_file.hpp"
#include "vision/input_file.hpp"

namespace procam::render {
namespace {

struct Material {
  glm::vec3 kd{1, 1, 1};
  std::string map_kd;
};

// A material library the OBJ names; one that does not exist is passed over (OBJ files often name
// libraries they were not shipped with), one that cannot be read is an error.
std::expected<std::map<std::string, Material>, std::string> loadMtl(
    const std::filesystem::path& path) {
  std::map<std::string, Material> out;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return out;
  auto text =
      vision::readInputFile(path, vision::InputKind::kSmallText,
                            "an MTL material library of at most " +
                                vision::byteSize(vision::maxBytes(vision::InputKind::kSmallText)));
  if (!text) return std::unexpected(text.error());
  std::istringstream in(*text);
  std::string line, current;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "newmtl") {
      ls >> current;
      out[current];
    } else if (key == "Kd" && !current.empty()) {
      ls >> out[current].kd.x >> out[current].kd.y >> out[current].kd.z;
    } else if (key == "map_Kd" && !current.empty()) {
      // Options (-s, -o ...) precede the file name; the name is the last word.
      std::string word;
      while (ls >> word) out[current].map_kd = word;
    }
  }
  return out;
}

// Resolves a 1-based or negative OBJ index against `count` items.
bool resolve(long long i, std::size_t count, std::size_t& out) {
  if (i > 0 && static_cast<std::size_t>(i) <= count)
    out = static_cast<std::size_t>(i - 1);
  else if (i < 0 && static_cast<std::size_t>(-i) <= count)
    out = count - static_cast<std::size_t>(-i);
  else
    return false;
  return true;
}

}  // namespace

std::expected<Mesh, std::string> loadObj(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto text = vision::readInputFile(
      path, vision::InputKind::kMesh,
      "an OBJ file of at most " + vision::byteSize(vision::maxBytes(vision::InputKind::kMesh)));
  if (!text) return std::unexpected(text.error());
  std::istringstream in(std::move(*text));
  std::vector<glm::vec3> v, vn;
  std::vector<glm::vec2> vt;
  std::map<std::string, Material> materials;
  Material current;
  std::string texture_name;
  std::map<std::tuple<std::size_t, long long, long long>, std::uint32_t> index_of;
  Mesh mesh;
  bool any_uv = false, any_normal = false;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    const std::string where = file + ":" + std::to_string(line_no);
    if (key == "v") {
      glm::vec3 p;
      if (!(ls >> p.x >> p.y >> p.z))
        return std::unexpected(where + ": 'v' needs three numbers, got '" + line + "'");
      v.push_back(p);
    } else if (key == "vt") {
      glm::vec2 t;
      if (!(ls >> t.x >> t.y))
        return std::unexpected(where + ": 'vt' needs two numbers, got '" + line + "'");
      vt.emplace_back(t.x, 1.0f - t.y);  // OBJ's v grows upwards, image rows downwards
    } else if (key == "vn") {
      glm::vec3 n;
      if (!(ls >> n.x >> n.y >> n.z))
        return std::unexpected(where + ": 'vn' needs three numbers, got '" + line + "'");
      vn.push_back(n);
    } else if (key == "mtllib") {
      std::string name;
      ls >> name;
      auto library = loadMtl(path.parent_path() / name);
      if (!library) return std::unexpected(where + ": mtllib: " + library.error());
      for (auto& [k, m] : *library) materials[k] = m;
    } else if (key == "usemtl") {
      std::string name;
      ls >> name;
      auto it = materials.find(name);
      current = it != materials.end() ? it->second : Material{};
      if (texture_name.empty() && !current.map_kd.empty()) texture_name = current.map_kd;
    } else if (key == "f") {
      std::vector<std::uint32_t> face;
      std::string corner;
      while (ls >> corner) {
        long long iv = 0, it = 0, in_ = 0;
        char slash = 0;
        std::istringstream cs(corner);
        cs >> iv;
        if (cs.peek() == '/') {
          cs >> slash;
          if (cs.peek() != '/') cs >> it;
          if (cs.peek() == '/') {
            cs >> slash;
            cs >> in_;
          }
        }
        std::size_t pv = 0, pt = 0, pn = 0;
        if (!resolve(iv, v.size(), pv))
          return std::unexpected(where + ": face corner '" + corner + "': vertex index out of " +
                                 "range (" + std::to_string(v.size()) + " vertices so far)");
        const bool has_t = it != 0 && resolve(it, vt.size(), pt);
        const bool has_n = in_ != 0 && resolve(in_, vn.size(), pn);
        const auto key3 = std::make_tuple(pv, has_t ? static_cast<long long>(pt) : -1,
                                          has_n ? static_cast<long long>(pn) : -1);
        auto [slot, inserted] =
            index_of.try_emplace(key3, static_cast<std::uint32_t>(mesh.positions.size()));
        if (inserted) {
          mesh.positions.push_back(v[pv]);
          mesh.uvs.push_back(has_t ? vt[pt] : glm::vec2(0));
          mesh.normals.push_back(has_n ? vn[pn] : glm::vec3(0));
          mesh.colors.push_back(current.kd);
          any_uv = any_uv || has_t;
          any_normal = any_normal || has_n;
        } else if (mesh.colors[slot->second] != current.kd) {
          // Same corner under another material: its own vertex, so each keeps its colour.
          slot->second = static_cast<std::uint32_t>(mesh.positions.size());
          mesh.positions.push_back(v[pv]);
          mesh.uvs.push_back(has_t ? vt[pt] : glm::vec2(0));
          mesh.normals.push_back(has_n ? vn[pn] : glm::vec3(0));
          mesh.colors.push_back(current.kd);
        }
        face.push_back(slot->second);
      }
      if (face.size() < 3)
        return std::unexpected(where + ": face with " + std::to_string(face.size()) +
                               " corners, expected 3 or more");
      for (std::size_t t = 2; t < face.size(); ++t)
        mesh.indices.insert(mesh.indices.end(), {face[0], face[t - 1], face[t]});
    }
  }
  if (mesh.indices.empty()) return std::unexpected(file + ": no faces");
  if (!any_uv) mesh.uvs.clear();
  if (!any_normal) computeNormals(mesh);
  if (!texture_name.empty()) {
    const auto tex_path = path.parent_path() / texture_name;
    auto texture = vision::readImageFile(tex_path, cv::IMREAD_UNCHANGED);
    if (!texture) return std::unexpected(file + ": map_Kd: " + texture.error());
    mesh.texture = std::move(*texture);
    if (mesh.texture.empty())
      return std::unexpected(tex_path.string() + ": map_Kd texture cannot be read as an image");
    if (mesh.texture.depth() == CV_16U) mesh.texture.convertTo(mesh.texture, CV_8U, 1.0 / 257.0);
    if (mesh.texture.channels() == 1) cv::cvtColor(mesh.texture, mesh.texture, cv::COLOR_GRAY2BGR);
  }
  if (auto e = checkMesh(mesh, file); !e.empty()) return std::unexpected(e);
  return mesh;
}

}  // namespace procam::render
