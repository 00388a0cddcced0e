// render's PLY goes through vision/ply_io: a mesh written by render::writePly reads back with the
// same positions and triangles, its colours as reflectance (luminance, grey on reading); a file
// vision writes (with normals) reads into a render Mesh; bad files name the file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "render/mesh_io.hpp"
#include "tests/render/render_test_support.hpp"
#include "vision/ply_io.hpp"

namespace procam::render::test {
namespace {

namespace fs = std::filesystem;

TEST(MeshPly, RoundTripThroughVision) {
  const fs::path dir =
      fs::temp_directory_path() / ("procam_mesh_ply_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Mesh m = quad({-1, 2, 3}, {4, 0, 0}, {0, 5, 0}, 3);
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    m.colors.emplace_back(0.1f * static_cast<float>(i % 7), 0.5f, 1.0f);
  ASSERT_TRUE(writePly(dir / "m.ply", m).has_value());
  auto back = loadMesh(dir / "m.ply");
  ASSERT_TRUE(back.has_value()) << back.error();
  ASSERT_EQ(back->positions.size(), m.positions.size());
  EXPECT_EQ(back->indices, m.indices);
  ASSERT_EQ(back->colors.size(), m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_EQ(back->positions[i], m.positions[i]);
    const float y = 0.2126f * m.colors[i].r + 0.7152f * m.colors[i].g + 0.0722f * m.colors[i].b;
    EXPECT_NEAR(back->colors[i].r, y, 1e-6f);
    EXPECT_EQ(back->colors[i].r, back->colors[i].g);
  }

  vision::PointCloud cloud;
  cloud.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  cloud.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  ASSERT_TRUE(vision::writeCloudPly(dir / "c.ply", cloud).has_value());
  auto c = loadPly(dir / "c.ply");
  ASSERT_TRUE(c.has_value()) << c.error();
  ASSERT_EQ(c->normals.size(), 3u);
  EXPECT_EQ(c->normals[1], glm::vec3(0, 0, 1));
  EXPECT_TRUE(c->indices.empty());

  std::FILE* f = std::fopen((dir / "bad.ply").c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("not a ply\n", f);
  std::fclose(f);
  auto bad = loadMesh(dir / "bad.ply");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("bad.ply"), std::string::npos) << bad.error();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace procam::render::test
