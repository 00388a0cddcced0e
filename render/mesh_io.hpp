#pragma once
// Mesh files: PLY (through vision/ply_io: positions, normals, reflectance as grey colour, faces),
// Wavefront OBJ with its MTL (one diffuse texture, map_Kd; Kd colours become vertex colours) and
// glTF 2.0 (.gltf, .glb: node transforms, base colour factor, vertex colour and texture).
// Errors name the file, the line or element, the value found and what was expected.
#include <expected>
#include <filesystem>
#include <string>

#include "render/mesh.hpp"

namespace procam::render {

// By extension: .ply, .obj, .gltf or .glb (case-insensitive).
std::expected<Mesh, std::string> loadMesh(const std::filesystem::path& path);
std::expected<Mesh, std::string> loadPly(const std::filesystem::path& path);
std::expected<Mesh, std::string> loadObj(const std::filesystem::path& path);
// The default scene (or every root node) flattened into world coordinates, in the file's units
// (glTF's are metres); all base-colour textures are packed into the Mesh's one texture.
std::expected<Mesh, std::string> loadGltf(const std::filesystem::path& path);

// Binary little-endian PLY through vision::writeMeshPly: x y z, reflectance (the colours'
// luminance) when the mesh has colours, and triangles; written beside `path`, then renamed.
std::expected<void, std::string> writePly(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace procam::render
