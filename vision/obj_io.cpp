#include "vision/obj_io.hpp"

#include <cstdio>

#include "vision/atomic_file.hpp"
#include "vision/ply_io.hpp"

namespace procam::vision {

std::expected<void, std::string> writeMeshObj(const std::filesystem::path& path,
                                              const TriangleMesh& mesh) {
  std::string out = "# procam surface model\n";
  out.reserve(mesh.vertices.size() * 32 + mesh.faces.size() * 24);
  char line[96];
  for (const auto& v : mesh.vertices) {
    // %.9g keeps every bit of a float, so a round trip through OBJ is exact.
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", double(v[0]), double(v[1]),
                  double(v[2]));
    out += line;
  }
  for (const auto& f : mesh.faces) {
    std::snprintf(line, sizeof line, "f %d %d %d\n", f[0] + 1, f[1] + 1, f[2] + 1);
    out += line;
  }
  return writeBytesAtomically(path, out);
}

}  // namespace procam::vision
