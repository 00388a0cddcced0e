// The PLY reader against counts a file cannot hold (vision/ply_io.cpp): element counts past what
// the body has room for are refused before anything is reserved, list lengths at or past 2^31
// and vertex indices that would wrap are refused instead of misread, and what is not a regular
// file is refused before it is read. Each message names the file and what was expected.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/temp_dir.hpp"
#include "vision/ply_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

class PlyBounds : public ::testing::Test {
 protected:
  fs::path write(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_.path() / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  // The error, after checking it names the file and says what was expected.
  std::string refusal(const fs::path& p) {
    const auto r = readPly(p);
    EXPECT_FALSE(r.has_value()) << p;
    if (r) return {};
    EXPECT_EQ(r.error().rfind(p.string() + ":", 0), 0u) << r.error();
    EXPECT_NE(r.error().find("expected"), std::string::npos) << r.error();
    return r.error();
  }
  test::TempDir dir_;
};

template <class T>
std::string bytesOf(T v) {
  static_assert(std::endian::native == std::endian::little);
  std::string s(sizeof v, '\0');
  std::memcpy(s.data(), &v, sizeof v);
  return s;
}

const std::string kBinaryHeader = "ply\nformat binary_little_endian 1.0\n";

TEST_F(PlyBounds, VertexCountPastTheFileIsRefusedBeforeReserving) {
  const auto e = refusal(write("huge.ply", kBinaryHeader +
                                               "element vertex 2147483648\nproperty float x\n"
                                               "property float y\nproperty float z\nend_header\n" +
                                               std::string(24, '\0')));
  EXPECT_NE(e.find("element vertex 2147483648"), std::string::npos) << e;
  const auto f = refusal(write("big.ply", kBinaryHeader +
                                              "element vertex 3\nproperty float x\nproperty "
                                              "float y\nproperty float z\nend_header\n" +
                                              std::string(35, '\0')));
  EXPECT_NE(f.find("needs at least 12 bytes each"), std::string::npos) << f;
  EXPECT_NE(f.find("a count the file holds"), std::string::npos) << f;
}

TEST_F(PlyBounds, FaceCountPastTheFileIsRefused) {
  const auto e = refusal(write("faces.ply", kBinaryHeader +
                                                "element vertex 1\nproperty float x\nproperty "
                                                "float y\nproperty float z\nelement face "
                                                "1000000000\nproperty list uchar int "
                                                "vertex_indices\nend_header\n" +
                                                std::string(12 + 13, '\0')));
  EXPECT_NE(e.find("element face 1000000000"), std::string::npos) << e;
}

TEST_F(PlyBounds, AsciiCountsAreCheckedToo) {
  const auto e = refusal(write("ascii.ply",
                               "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float "
                               "x\nproperty float y\nproperty float z\nend_header\n0 0 0\n"));
  EXPECT_NE(e.find("element vertex 4000000000"), std::string::npos) << e;
}

TEST_F(PlyBounds, ElementsWithoutPropertiesCannotLoopPastTheFile) {
  const auto e = refusal(
      write("empty_elements.ply", kBinaryHeader +
                                      "element vertex 1\nproperty float x\nproperty float y\n"
                                      "property float z\nelement junk 9000000000000000000\n"
                                      "end_header\n" +
                                      std::string(12, '\0')));
  EXPECT_NE(e.find("element junk"), std::string::npos) << e;
}

TEST_F(PlyBounds, ListLengthsFrom2To31AreRefusedNotMisread) {
  const std::string header = kBinaryHeader +
                             "element vertex 3\nproperty float x\nproperty float y\nproperty "
                             "float z\nelement face 1\nproperty list uint int "
                             "vertex_indices\nend_header\n";
  const std::string vertices(36, '\0');
  const auto e = refusal(
      write("list.ply", header + vertices + bytesOf<std::uint32_t>(2147483648u) + bytesOf(0)));
  EXPECT_NE(e.find("list length 2147483648"), std::string::npos) << e;
  EXPECT_NE(e.find("below 2^31"), std::string::npos) << e;
  // A list that claims more than the file holds ends with the file.
  const auto f = refusal(
      write("short_list.ply", header + vertices + bytesOf<std::uint32_t>(1000000) + bytesOf(0)));
  EXPECT_NE(f.find("file ends inside element face 0"), std::string::npos) << f;
}

TEST_F(PlyBounds, VertexIndicesThatWouldWrapAreRefused) {
  const std::string header = kBinaryHeader +
                             "element vertex 3\nproperty float x\nproperty float y\nproperty "
                             "float z\nelement face 1\nproperty list uchar uint "
                             "vertex_indices\nend_header\n";
  const auto e =
      refusal(write("index.ply", header + std::string(36, '\0') + bytesOf<std::uint8_t>(3) +
                                     bytesOf(0u) + bytesOf(1u) + bytesOf(3000000000u)));
  EXPECT_NE(e.find("names vertex 3000000000"), std::string::npos) << e;
}

TEST_F(PlyBounds, FloatListCountsAreRefused) {
  const auto e = refusal(
      write("float_count.ply", kBinaryHeader +
                                   "element vertex 1\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 1\nproperty list float int "
                                   "vertex_indices\nend_header\n" +
                                   std::string(12 + 8, '\0')));
  EXPECT_NE(e.find("integer count type"), std::string::npos) << e;
}

TEST_F(PlyBounds, FoldersAndDevicesAreRefusedUnread) {
  fs::create_directory(dir_.path() / "d.ply");
  EXPECT_NE(refusal(dir_.path() / "d.ply").find("is a directory"), std::string::npos);
  const auto r = readPly("/dev/zero");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("/dev/zero: is a character device"), std::string::npos) << r.error();
}

TEST_F(PlyBounds, GoodFilesStillRead) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  const fs::path p = dir_.path() / "good.ply";
  ASSERT_TRUE(writeMeshPly(p, mesh));
  const auto r = readPly(p);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->cloud.points.size(), 3u);
  ASSERT_EQ(r->faces.size(), 1u);
  EXPECT_EQ(r->faces[0], cv::Vec3i(0, 1, 2));
  const auto ascii = readPly(write("ascii_good.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                   "property float y\nproperty float z\nelement face 1\nproperty "
                                   "list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 "
                                   "0\n3 0 1 2"));
  ASSERT_TRUE(ascii) << ascii.error();
  EXPECT_EQ(ascii->faces.size(), 1u);
}

}  // namespace
}  // namespace procam::vision
