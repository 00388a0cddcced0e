#pragma once
// PLY files for clouds and meshes (Turk's format as the Stanford range-data tools wrote it).
// Reading accepts ascii, binary_little_endian and binary_big_endian, any scalar property types,
// and skips elements and properties it does not use. Writing is binary little-endian, to a
// temporary name beside the target that is renamed at the end, so a failure leaves nothing.
#include <bit>
#include <cstring>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vision/mesh.hpp"

namespace procam::vision {

// What was in the file: vertex x y z (required), nx ny nz and reflectance when present, faces as
// triangles (polygons are fanned). Faces that index outside the vertices are an error.
struct PlyContent {
  PointCloud cloud;
  std::vector<cv::Vec3i> faces;
};

std::expected<PlyContent, std::string> readPly(const std::filesystem::path& path);

// Writes x y z (float), nx ny nz when the cloud has normals, reflectance when it has it.
std::expected<void, std::string> writeCloudPly(const std::filesystem::path& path,
                                               const PointCloud& cloud);
// Writes vertices (with reflectance when present) and triangles.
std::expected<void, std::string> writeMeshPly(const std::filesystem::path& path,
                                              const TriangleMesh& mesh);

// What every PLY writer here shares (the scan's cloud in triangulation_io.cpp too): the header of
// a binary little-endian file with the vertex properties in order ("float x", "uchar red", ...)
// and, when given, a triangle list; and a value's little-endian bytes appended to the body.
std::string plyHeader(std::string_view comment, std::size_t vertices,
                      const std::vector<std::string>& vertex_properties,
                      std::optional<std::size_t> triangles = std::nullopt);
template <class T>
void plyAppend(std::string& out, T value) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little-endian");
  char b[sizeof value];
  std::memcpy(b, &value, sizeof value);
  out.append(b, sizeof value);
}

}  // namespace procam::vision
