// Mesh files by extension: the one place that knows which loader reads which file.
#include <algorithm>
#include <cctype>

#include "render/mesh_io.hpp"

namespace procam::render {

std::expected<Mesh, std::string> loadMesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return loadPly(path);
  if (ext == ".obj") return loadObj(path);
  if (ext == ".gltf" || ext == ".glb") return loadGltf(path);
  return std::unexpected(path.string() + ": mesh extension '" + ext +
                         "', expected .ply, .obj, .gltf or .glb");
}

}  // namespace procam::render
