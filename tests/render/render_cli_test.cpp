// `procam render` as a user runs it: two projector-camera calibrations, a plane as the surface
// and an image (or a .glb scene) as the scene give each projector a drive image, a packed frame and
// a 16-bit blend mask that ramps across the overlap; bad input gets one message naming the option
// and exit 2.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <opencv2/imgcodecs.hpp>

#include "render/mesh_io.hpp"
#include "tests/render/render_test_support.hpp"
#include "tests/support/run_command.hpp"
#include "vision/calib_io.hpp"

namespace procam::render::test {
namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

procam::test::CommandResult procam(const std::vector<std::string>& args) {
  std::string cmd = quoted(PROCAM_BINARY) + " render";
  for (const auto& a : args) cmd += " " + quoted(a);
  return procam::test::runCommand(cmd);
}

// Where projector pixel (u, v) of `rig` meets the wall z = 2000 mm (camera frame).
cv::Vec3d onWall(const vision::ProCamRig& rig, double u, double v) {
  const cv::Matx33d& K = rig.projector.K;
  const cv::Vec3d d_proj((u - K(0, 2)) / K(0, 0), (v - K(1, 2)) / K(1, 1), 1);
  const cv::Matx33d Rt = rig.cam_to_proj.R.t();
  const cv::Vec3d centre = -(Rt * rig.cam_to_proj.T), d = Rt * d_proj;
  return centre + d * ((2000 - centre[2]) / d[2]);
}

double bilinear16(const cv::Mat& m, double x, double y) {
  const int x0 = std::min(static_cast<int>(x), m.cols - 2),
            y0 = std::min(static_cast<int>(y), m.rows - 2);
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int xx, int yy) { return m.at<std::uint16_t>(yy, xx) / 65535.0; };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (sharedContext(&why) == nullptr) GTEST_SKIP() << "no EGL: " << why;
    dir_ = fs::temp_directory_path() /
           ("procam_render_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // World = the camera's frame (x right, y down, z forward); two projectors 250 mm either side
    // of the camera, turned 4 degrees inwards, so their images overlap on the wall at 2 m.
    for (int i = 0; i < 2; ++i) {
      vision::ProCamRig rig;
      rig.camera.K = cv::Matx33d(600, 0, 319.5, 0, 600, 239.5, 0, 0, 1);
      rig.camera.size = {640, 480};
      rig.projector.K = cv::Matx33d(200, 0, 79.5, 0, 200, 59.5, 0, 0, 1);
      rig.projector.size = {160, 120};
      const double side = i == 0 ? -1 : 1, a = side * 4 * M_PI / 180;
      rig.cam_to_proj.R =
          cv::Matx33d(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
      // X_proj = R X_cam + T with the projector centre at (side * 250, 0, 0) in the camera frame.
      rig.cam_to_proj.T = -(rig.cam_to_proj.R * cv::Vec3d(side * 250, 0, 0));
      rig.camera_rms_px = rig.projector_rms_px = rig.joint_rms_px = 0.3;
      const fs::path f = dir_ / ("unit" + std::to_string(i) + ".yaml");
      auto ok = vision::writeRigCalibration(f, rig);
      ASSERT_TRUE(ok.has_value()) << (ok ? "" : ok.error());
      calib_.push_back(f.string());
      rigs_.push_back(rig);
    }
    const Mesh wall = quad({-1500, -1100, 2000}, {3000, 0, 0}, {0, 2200, 0}, 8);
    mesh_ = (dir_ / "surface.ply").string();
    ASSERT_TRUE(writePly(mesh_, wall).has_value());
    scene_ = (dir_ / "picture.png").string();
    ASSERT_TRUE(cv::imwrite(scene_, smoothPicture({320, 240}, 1)));
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  fs::path dir_;
  std::vector<std::string> calib_;
  std::vector<vision::ProCamRig> rigs_;
  std::string mesh_, scene_;
};

TEST_F(RenderCli, HelpNamesTheOptions) {
  const auto r = procam({"--help"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const char* o : {"--calib", "--mesh", "--eye", "--scene", "--out"})
    EXPECT_NE(r.out.find(o), std::string::npos) << o << " missing from\n" << r.out;
}

TEST_F(RenderCli, WritesFramesPackedFramesAndBlendMasks) {
  const fs::path out = dir_ / "out";
  const auto r =
      procam({"--calib", calib_[0], calib_[1], "--mesh", mesh_, "--eye", "0,0,0", "--scene", scene_,
              "--out", out.string(), "--eye-size", "160x120", "--ramp", "16"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  // Exactly the six outputs: no temporary names left behind.
  EXPECT_EQ(names, (std::vector<std::string>{"projector0_blend.png", "projector0_frame.png",
                                             "projector0_packed.png", "projector1_blend.png",
                                             "projector1_frame.png", "projector1_packed.png"}));
  std::vector<cv::Mat> masks;
  for (int i = 0; i < 2; ++i) {
    const std::string p = (out / ("projector" + std::to_string(i))).string();
    const cv::Mat frame = cv::imread(p + "_frame.png", cv::IMREAD_UNCHANGED);
    const cv::Mat packed = cv::imread(p + "_packed.png", cv::IMREAD_UNCHANGED);
    const cv::Mat blend = cv::imread(p + "_blend.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(frame.type(), CV_8UC3);
    ASSERT_EQ(packed.type(), CV_8UC3);
    ASSERT_EQ(blend.type(), CV_16UC1);
    EXPECT_EQ(blend.size(), cv::Size(160, 120));
    EXPECT_EQ(frame.size(), cv::Size(160, 120));
    EXPECT_GT(cv::mean(frame)[0] + cv::mean(frame)[1] + cv::mean(frame)[2], 10.0)
        << "the picture must reach the projector";
    EXPECT_GT(cv::countNonZero(packed.reshape(1)), 0);
    // Full light where only this projector reaches the wall, a ramp across the overlap.
    double lo = 0, hi = 0;
    cv::minMaxLoc(blend, &lo, &hi);
    EXPECT_GT(hi, 65000);
    EXPECT_GT(cv::countNonZero((blend > 6553) & (blend < 58982)), 160 * 8);
    masks.push_back(blend);
  }
  // The written masks add to one on the wall: each pixel of projector 0 is traced to the wall
  // (z = 2000 mm) and into projector 1, whose mask is sampled there (bilinear: the masks are
  // piecewise smooth, so 1 % covers the interpolation).
  long overlap = 0;
  double worst = 0;
  // Rows within a ramp (16 px) of the images' top and bottom are left out: there both
  // projectors' ramps end together, alpha changes steeply (the normaliser sum w is small) and a
  // bilinear sample of the other mask is no longer within 1 % (render_blend_tests checks those
  // points exactly, on the GPU's own values).
  for (int v = 16; v < 120 - 16; v += 3)
    // Columns start and end 2 px inside projector 0's image: its outermost pixels have weight
    // 1 / ramp, so projector 1's mask steps by about that much at projector 0's footprint edge,
    // and a bilinear sample must not straddle the step.
    for (int u = 2; u < 158; u += 3) {
      const cv::Vec3d X = onWall(rigs_[0], u, v);
      const cv::Vec3d q =
          rigs_[1].projector.K * (rigs_[1].cam_to_proj.R * X + rigs_[1].cam_to_proj.T);
      const double x = q[0] / q[2], y = q[1] / q[2];
      if (!(x >= 0 && y >= 16 && x <= 159 && y <= 119 - 16)) continue;
      ++overlap;
      const double sum = masks[0].at<std::uint16_t>(v, u) / 65535.0 + bilinear16(masks[1], x, y);
      worst = std::max(worst, std::abs(sum - 1));
    }
  std::printf("render cli: masks sum to one within %.4f over %ld points of the overlap\n", worst,
              overlap);
  EXPECT_GT(overlap, 500);
  EXPECT_LT(worst, 0.01) << "over " << overlap << " points of the overlap";
}

// `procam render --scene model.glb`: a red square 1.2 m wide in metres, 1.9 m in front of the
// camera (just before the wall), scaled to millimetres by --scene-scale; the projectors must show
// red where it lands on the wall and little else.
TEST_F(RenderCli, RendersAGlbScene) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  const float pos[12] = {-0.6f, -0.6f, 1.9f, 0.6f,  -0.6f, 1.9f,
                         0.6f,  0.6f,  1.9f, -0.6f, 0.6f,  1.9f};
  const std::uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
  m.buffers.emplace_back();
  auto& buf = m.buffers[0].data;
  buf.resize(sizeof pos + sizeof idx);
  std::memcpy(buf.data(), pos, sizeof pos);
  std::memcpy(buf.data() + sizeof pos, idx, sizeof idx);
  for (std::size_t k = 0; k < 2; ++k) {
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = k == 0 ? 0 : sizeof pos;
    v.byteLength = k == 0 ? sizeof pos : sizeof idx;
    m.bufferViews.push_back(v);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(k);
    a.componentType = k == 0 ? TINYGLTF_COMPONENT_TYPE_FLOAT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.type = k == 0 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_SCALAR;
    a.count = k == 0 ? 4 : 6;
    if (k == 0) {
      a.minValues = {-0.6, -0.6, 1.9};
      a.maxValues = {0.6, 0.6, 1.9};
    }
    m.accessors.push_back(a);
  }
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = 0;
  prim.indices = 1;
  prim.material = 0;
  tinygltf::Material red;
  red.pbrMetallicRoughness.baseColorFactor = {1.0, 0.0, 0.0, 1.0};
  m.materials.push_back(red);
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene sc;
  sc.nodes = {0};
  m.scenes.push_back(sc);
  const fs::path glb = dir_ / "square.glb";
  tinygltf::TinyGLTF writer;
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&m, glb.string(), true, true, false, true));

  const fs::path out = dir_ / "out";
  const auto r = procam({"--calib", calib_[0], calib_[1], "--mesh", mesh_, "--eye", "0,0,0",
                         "--scene", glb.string(), "--scene-scale", "1000", "--out", out.string(),
                         "--eye-size", "160x120", "--ramp", "16"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (int i = 0; i < 2; ++i) {
    const cv::Mat frame =
        cv::imread((out / ("projector" + std::to_string(i) + "_frame.png")).string());
    ASSERT_FALSE(frame.empty());
    const cv::Scalar mean = cv::mean(frame);  // B, G, R
    EXPECT_GT(mean[2], 20.0) << "projector " << i << ": the red square must reach it";
    EXPECT_LT(mean[0] + mean[1], 0.05 * mean[2]) << "projector " << i << ": only red";
  }
}

TEST_F(RenderCli, BadInputNamesTheOptionAndExits2) {
  const std::string out = (dir_ / "out").string();
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expect;  // all of these in the message
  };
  const std::vector<Case> cases = {
      {{"--calib", calib_[0], "--mesh", mesh_, "--eye", "0,0", "--scene", scene_, "--out", out},
       {"--eye", "'0,0'", "X,Y,Z"}},
      {{"--calib", calib_[0], "--mesh", (dir_ / "missing.ply").string(), "--eye", "0,0,0",
        "--scene", scene_, "--out", out},
       {"--mesh", "missing.ply"}},
      {{"--calib", mesh_, "--mesh", mesh_, "--eye", "0,0,0", "--scene", scene_, "--out", out},
       {"--calib", "surface.ply"}},
      {{"--calib", calib_[0], "--mesh", mesh_, "--eye", "0,0,0", "--scene", calib_[1], "--out",
        out},
       {"--scene", ".yaml", "expected .obj, .ply, .gltf, .glb, .png or .jpg"}},
      {{"--calib", calib_[0], "--mesh", mesh_, "--eye", "0,0,0", "--scene", scene_, "--out", out,
        "--eye-size", "12x9"},
       {"--eye-size", "'12x9'", "WxH"}},
      {{"--mesh", mesh_, "--eye", "0,0,0", "--scene", scene_, "--out", out}, {"--calib"}},
      {{"--calib", calib_[0], "--mesh", mesh_, "--eye", "0,0,0", "--scene", scene_, "--out", out,
        "--scene-scale", "-3"},
       {"--scene-scale", "'-3'", "positive"}},
  };
  for (const auto& c : cases) {
    const auto r = procam(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    for (const auto& e : c.expect)
      EXPECT_NE(r.out.find(e), std::string::npos) << e << " in\n" << r.out;
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for bad input";
  }
}

}  // namespace
}  // namespace procam::render::test
