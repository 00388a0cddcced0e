#pragma once
// Mesh files: PLY (ascii and binary, as triangulation writes and MeshLab/Blender read) and
// Wavefront OBJ with its MTL (one diffuse texture, map_Kd; Kd colours become vertex colours).
// Errors name the file, the line or element, the value found and what was expected.
#include <expected>
#include <filesystem>
#include <string>

#include "render/mesh.hpp"

namespace procam::render {

// By extension: .ply or .obj (case-insensitive).
std::expected<Mesh, std::string> loadMesh(const std::filesystem::path& path);
std::expected<Mesh, std::string> loadPly(const std::filesystem::path& path);
std::expected<Mesh, std::string> loadObj(const std::filesystem::path& path);

// Binary little-endian PLY: x y z [nx ny nz] [s t] [red green blue] and vertex_indices faces.
// Written to a temporary name beside `path`, then renamed.
std::expected<void, std::string> writePly(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace procam::render
