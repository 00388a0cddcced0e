// glTF scenes (render/mesh_gltf.cpp). The test writes its own asset with tinygltf's writer, as
// .glb (everything in one binary, the texture in a buffer view) and as .gltf (JSON beside a .bin
// and a .png): a parent node with translation, rotation and scale whose textured quad (indexed,
// unsigned short) must land where the node tree puts it with its texture, and a child node with
// a matrix (beside and behind the quad) holding an untextured triangle strip with COLOR_0 and a
// base colour factor, no normals. Then the loaded scene is drawn by pass 1 and its texels must
// appear in the desired image.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstring>
#include <filesystem>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/mesh_io.hpp"
#include "tests/render/render_test_support.hpp"

namespace procam::render::test {
namespace {

namespace fs = std::filesystem;

glm::dvec3 a(const glm::dmat4& m, const glm::dvec3& p) {
  return glm::dvec3(m * glm::dvec4(p, 1.0));
}

// 8x4 texels, each its own colour (B, G, R distinct per texel).
cv::Mat texelPicture() {
  cv::Mat m(4, 8, CV_8UC3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x)
      m.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(20 + 28 * x), static_cast<uchar>(40 + 50 * y),
                    static_cast<uchar>(200 - 20 * x - 10 * y));
  return m;
}

// Appends raw bytes to buffer 0 as a new buffer view (4-byte aligned); returns its index.
int addView(tinygltf::Model& m, const void* data, std::size_t bytes) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4 != 0) buf.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = bytes;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  m.bufferViews.push_back(v);
  return static_cast<int>(m.bufferViews.size() - 1);
}

int addAccessor(tinygltf::Model& m, const void* data, std::size_t bytes, int component, int type,
                std::size_t count, bool normalized = false) {
  tinygltf::Accessor a;
  a.bufferView = addView(m, data, bytes);
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size() - 1);
}

struct Asset {
  glm::dmat4 parent, child;  // the node transforms the file holds, as the test computes them
  std::vector<glm::vec3> quad{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  std::vector<glm::vec2> quad_uv{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<glm::vec3> strip{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}};
  glm::vec4 factor{0.5f, 1.0f, 0.25f, 1.0f};
  std::vector<std::uint8_t> strip_colors{255, 255, 255, 255, 128, 0,  0, 255,
                                         255, 255, 255, 255, 64,  64, 64};  // normalised u8 RGB
};

tinygltf::Model makeModel(const Asset& a, bool image_file) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "procam gltf_test";
  m.buffers.emplace_back();
  const std::uint16_t quad_idx[6] = {0, 1, 2, 0, 2, 3};

  tinygltf::Primitive quad;
  quad.mode = TINYGLTF_MODE_TRIANGLES;
  quad.attributes["POSITION"] = addAccessor(m, a.quad.data(), a.quad.size() * 12,
                                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 4);
  m.accessors.back().minValues = {0, 0, 0};
  m.accessors.back().maxValues = {2, 1, 0};
  quad.attributes["TEXCOORD_0"] = addAccessor(m, a.quad_uv.data(), a.quad_uv.size() * 8,
                                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 4);
  quad.indices = addAccessor(m, quad_idx, sizeof quad_idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                             TINYGLTF_TYPE_SCALAR, 6);
  quad.material = 0;

  tinygltf::Primitive strip;
  strip.mode = TINYGLTF_MODE_TRIANGLE_STRIP;
  strip.attributes["POSITION"] = addAccessor(m, a.strip.data(), a.strip.size() * 12,
                                             TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 5);
  m.accessors.back().minValues = {0, 0, 0};
  m.accessors.back().maxValues = {1, 2, 0};
  strip.attributes["COLOR_0"] =
      addAccessor(m, a.strip_colors.data(), a.strip_colors.size(),
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC3, 5, true);
  strip.material = 1;

  tinygltf::Image image;
  image.name = "texels";
  if (image_file) {
    image.uri = "texels.png";
  } else {
    std::vector<uchar> png;
    cv::imencode(".png", texelPicture(), png);
    image.bufferView = addView(m, png.data(), png.size());
    image.mimeType = "image/png";
  }
  m.images.push_back(image);
  tinygltf::Texture tex;
  tex.source = 0;
  m.textures.push_back(tex);
  tinygltf::Material textured, plain;
  textured.pbrMetallicRoughness.baseColorTexture.index = 0;
  plain.pbrMetallicRoughness.baseColorFactor = {a.factor.r, a.factor.g, a.factor.b, a.factor.a};
  m.materials = {textured, plain};

  tinygltf::Mesh m0, m1;
  m0.name = "quad";
  m0.primitives.push_back(quad);
  m1.name = "strip";
  m1.primitives.push_back(strip);
  m.meshes = {m0, m1};

  tinygltf::Node parent, child;
  parent.mesh = 0;
  parent.translation = {10, 20, 30};
  const glm::dquat q = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 0, 1));
  parent.rotation = {q.x, q.y, q.z, q.w};
  parent.scale = {3, 3, 3};
  parent.children = {1};
  child.mesh = 1;
  const glm::dmat4 cm = glm::translate(glm::dmat4(1.0), glm::dvec3(4, 0, -1));
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) child.matrix.push_back(cm[c][r]);
  m.nodes = {parent, child};
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  m.buffers[0].uri = "model.bin";
  return m;
}

class Gltf : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("procam_gltf_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    asset_.parent = glm::translate(glm::dmat4(1.0), glm::dvec3(10, 20, 30)) *
                    glm::mat4_cast(glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 0, 1))) *
                    glm::scale(glm::dmat4(1.0), glm::dvec3(3));
    asset_.child = asset_.parent * glm::translate(glm::dmat4(1.0), glm::dvec3(4, 0, -1));
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(bool binary) {
    tinygltf::TinyGLTF writer;
    // Images stay as the model names them (a buffer view, or a file the test writes itself).
    writer.SetImageWriter(nullptr, nullptr);
    const fs::path path = dir_ / (binary ? "model.glb" : "model.gltf");
    const tinygltf::Model model = makeModel(asset_, !binary);
    if (!binary) cv::imwrite((dir_ / "texels.png").string(), texelPicture());
    EXPECT_TRUE(writer.WriteGltfSceneToFile(&model, path.string(), false, binary, true, binary));
    return path;
  }

  fs::path dir_;
  Asset asset_;
};

void checkMesh(const Asset& a, const Mesh& m, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(m.positions.size(), 4u + 5u);
  ASSERT_EQ(m.triangleCount(), 2u + 3u);  // a quad and a 5-vertex strip
  ASSERT_EQ(m.uvs.size(), m.positions.size());
  ASSERT_EQ(m.colors.size(), m.positions.size());
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (std::size_t i = 0; i < 4; ++i) {
    const glm::dvec3 want(a.parent * glm::dvec4(glm::dvec3(a.quad[i]), 1.0));
    EXPECT_NEAR(glm::length(glm::dvec3(m.positions[i]) - want), 0.0, 1e-4) << "quad vertex " << i;
  }
  for (std::size_t i = 0; i < 5; ++i) {
    const glm::dvec3 want(a.child * glm::dvec4(glm::dvec3(a.strip[i]), 1.0));
    EXPECT_NEAR(glm::length(glm::dvec3(m.positions[4 + i]) - want), 0.0, 1e-4)
        << "strip vertex " << i;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m.colors[4 + i][c], a.factor[c] * a.strip_colors[3 * i + c] / 255.0f, 1e-6);
    // The strip lies in its node's z = const plane: normals along +-z (computed, none in the file).
    EXPECT_NEAR(std::abs(m.normals[4 + i].z), 1.0, 1e-5);
  }
  // Every strip triangle faces the same way as the first (strip winding alternation undone).
  const auto tri_normal = [&](std::size_t t) {
    const glm::dvec3 p0(m.positions[m.indices[3 * t]]), p1(m.positions[m.indices[3 * t + 1]]),
        p2(m.positions[m.indices[3 * t + 2]]);
    return glm::cross(p1 - p0, p2 - p0);
  };
  for (std::size_t t = 3; t < 5; ++t) EXPECT_GT(glm::dot(tri_normal(t), tri_normal(2)), 0.0);
  // The quad's texture: texel centres of the 8x4 picture, through the atlas remapping, hold the
  // picture's colours; the strip's coordinates point at white.
  ASSERT_FALSE(m.texture.empty());
  const cv::Mat pic = texelPicture();
  const glm::vec2 uv0 = m.uvs[0], uv2 = m.uvs[2];  // (0, 0) and (1, 1) of the quad
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const double s = (x + 0.5) / 8, t = (y + 0.5) / 4;
      const double u = uv0.x + s * (uv2.x - uv0.x), v = uv0.y + t * (uv2.y - uv0.y);
      const int ax = static_cast<int>(std::floor(u * m.texture.cols)),
                ay = static_cast<int>(std::floor(v * m.texture.rows));
      EXPECT_EQ(m.texture.at<cv::Vec3b>(ay, ax), pic.at<cv::Vec3b>(y, x)) << x << "," << y;
    }
  const glm::vec2 w = m.uvs[4];
  EXPECT_EQ(m.texture.at<cv::Vec3b>(static_cast<int>(w.y * m.texture.rows),
                                    static_cast<int>(w.x * m.texture.cols)),
            cv::Vec3b(255, 255, 255));
}

TEST_F(Gltf, BinaryAndTextFilesLoadTheNodeTree) {
  for (bool binary : {true, false}) {
    const fs::path path = write(binary);
    auto m = loadMesh(path);
    ASSERT_TRUE(m.has_value()) << m.error();
    checkMesh(asset_, *m, path.string());
  }
}

TEST_F(Gltf, BadFilesNameTheFile) {
  auto missing = loadGltf(dir_ / "missing.glb");
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().find("missing.glb"), std::string::npos) << missing.error();
  const fs::path junk = dir_ / "junk.gltf";
  {
    std::FILE* f = std::fopen(junk.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(
        "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 7}], \"scenes\": "
        "[{\"nodes\": [0]}]}",
        f);
    std::fclose(f);
  }
  auto bad = loadGltf(junk);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("junk.gltf"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("mesh"), std::string::npos) << bad.error();
  auto ext = loadMesh(dir_ / "scene.fbx");
  ASSERT_FALSE(ext.has_value());
  EXPECT_NE(ext.error().find(".gltf or .glb"), std::string::npos) << ext.error();
}

TEST_F(Gltf, PassOneDrawsTheTexture) {
  std::string why;
  EglContext* ctx = sharedContext(&why);
  if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
  auto scene = loadMesh(write(true));
  ASSERT_TRUE(scene.has_value()) << scene.error();
  // An eye straight above the quad's centre (world z up from the quad's plane z = 30).
  const glm::dvec3 centre(a(asset_.parent, {1.0, 0.5, 0}));
  const PinholeView eye =
      lookAtView(centre + glm::dvec3(0, 0, 20), centre, {0, 1, 0}, {160, 120}, 40);
  ProjectorSetup p = projectorAt(centre + glm::dvec3(0, 0, 40), centre, {64, 48}, 40);
  RendererOptions opt;
  opt.eye_size = {160, 120};
  opt.shading.lit = false;
  auto r = Renderer::create(*ctx, {p}, opt);
  ASSERT_TRUE(r.has_value()) << r.error();
  ASSERT_TRUE((*r)->setSurface(quad(centre - glm::dvec3(50, 50, 0), {100, 0, 0}, {0, 100, 0}, 2))
                  .has_value());
  ASSERT_TRUE((*r)->setScene(*scene).has_value());
  ASSERT_TRUE((*r)->renderDesired(eye).has_value());
  const cv::Mat img = (*r)->desiredImage();
  const cv::Mat pic = texelPicture();
  int matched = 0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      // Texel (x, y) of the quad at its centre in the file's quad coordinates, into the world.
      const glm::dvec3 X = a(asset_.parent, {2.0 * (x + 0.5) / 8, 1.0 * (y + 0.5) / 4, 0});
      const glm::dvec2 px = eye.pixelOf(X);
      const cv::Vec3b got = img.at<cv::Vec3b>(static_cast<int>(std::lround(px.y)),
                                              static_cast<int>(std::lround(px.x)));
      const cv::Vec3b want = pic.at<cv::Vec3b>(y, x);
      // sRGB texture -> linear -> sRGB target: the texel's value within a few levels (a texel
      // spans about 8 eye pixels; bilinear filtering half a pixel off its centre mixes in 6 % of
      // a neighbour, and neighbours differ by 10 to 50 levels).
      bool ok = true;
      for (int c = 0; c < 3; ++c) ok = ok && std::abs(int(got[c]) - int(want[c])) <= 6;
      matched += ok;
      EXPECT_TRUE(ok) << "texel " << x << "," << y << ": " << got << " vs " << want;
    }
  EXPECT_EQ(matched, 32);
}

}  // namespace
}  // namespace procam::render::test
