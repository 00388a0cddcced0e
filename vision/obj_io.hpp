#pragma once
// Wavefront OBJ for meshes, for tools that do not read PLY (v and f lines, 1-based indices).
#include <expected>
#include <filesystem>
#include <string>

#include "vision/mesh.hpp"

namespace procam::vision {

// Written to a temporary name and renamed, like the PLY writer.
std::expected<void, std::string> writeMeshObj(const std::filesystem::path& path,
                                              const TriangleMesh& mesh);

}  // namespace procam::vision
