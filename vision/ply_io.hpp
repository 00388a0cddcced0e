#pragma once
// PLY files for clouds and meshes (Turk's format as the Stanford range-data tools wrote it).
// Reading accepts ascii, binary_little_endian and binary_big_endian, any scalar property types,
// and skips elements and properties it does not use. Writing is binary little-endian, to a
// temporary name beside the target that is renamed at the end, so a failure leaves nothing.
#include <expected>
#include <filesystem>
#include <string>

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

}  // namespace procam::vision
