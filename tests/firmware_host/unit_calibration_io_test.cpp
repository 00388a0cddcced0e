// unit_calibration_io: a unit's calibration survives the YAML round trip bit for bit, plain
// cv::FileStorage reads what is written, and each kind of bad file gets one message naming the
// file, the field, the value and what was expected.
#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>
#include <fstream>
#include <string>

#include <opencv2/core/persistence.hpp>

#include "firmware_host/rig_calibration/unit_calibration_io.hpp"

namespace procam::unit {
namespace {

class UnitCalibrationIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("procam_calib_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  static DeviceCalibration device(const std::string& name, double f, cv::Size size, cv::Vec3d rvec,
                                  cv::Vec3d tvec, bool calibrated = true) {
    DeviceCalibration d;
    d.name = name;
    d.model.K = {f, 0, size.width / 2.0 + 0.37, 0, f * 1.001, size.height / 2.0 - 1.25, 0, 0, 1};
    d.model.dist = {-0.0812345678901, 0.0201, 0.00051, -0.00029, 0.0013, 0, 0, 0};
    d.model.dist_count = 5;
    d.model.size = size;
    d.world_to_device = vision::Pose::fromRodrigues(rvec, tvec);
    d.rms_px = 0.123456789;
    d.calibrated = calibrated;
    return d;
  }
  UnitCalibration sample() const {
    UnitCalibration u;
    u.cameras.push_back(
        device("cam_left", 480.1234567, {640, 480}, {1.9, 0.2, -0.3}, {-512.25, 901.5, 2600.125}));
    u.cameras.push_back(device("cam_right", 484.5, {640, 480}, {1.8, -0.2, 0.3}, {10, 20, 30}));
    u.projectors.push_back(device("wall_north", 900.5, {800, 600}, {1.5, 0, 0}, {1, 2, 3}));
    u.projectors.push_back(device("wall_south", 900, {800, 600}, {0, 0, 0}, {0, 0, 0}, false));
    u.projectors.back().rms_px = std::numeric_limits<double>::quiet_NaN();
    return u;
  }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // The sample written, then one line replaced (`from` must occur in the file).
  std::filesystem::path edited(const std::string& from, const std::string& to) {
    const auto good = dir_ / "good.yaml";
    EXPECT_TRUE(writeUnitCalibration(good, sample(), "default"));
    std::ifstream in(good);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from << " not in\n" << text;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return write("bad.yaml", text);
  }
  // After `anchor`: the first `from` becomes `to` and the first `from2` becomes `to2` ("" none);
  // with the data list, the first entry is dropped so `to` can stand in for it.
  std::filesystem::path edited(const std::string& anchor, const std::string& from,
                               const std::string& to, const std::string& from2,
                               const std::string& to2) {
    const auto good = dir_ / "good.yaml";
    EXPECT_TRUE(writeUnitCalibration(good, sample(), "default"));
    std::ifstream in(good);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto a = text.find(anchor);
    EXPECT_NE(a, std::string::npos) << anchor << " not in\n" << text;
    if (a == std::string::npos) return good;
    auto at = text.find(from, a);
    EXPECT_NE(at, std::string::npos) << from << " not after " << anchor;
    if (from == "data: [ ") {  // replace the first number
      const auto comma = text.find(',', at);
      text.replace(at, comma + 1 - at, to);
    } else {
      text.replace(at, from.size(), to);
    }
    if (!from2.empty()) {
      at = text.find(from2, a);
      EXPECT_NE(at, std::string::npos) << from2 << " not after " << anchor;
      if (at != std::string::npos) text.replace(at, from2.size(), to2);
    }
    return write("bad.yaml", text);
  }
  std::filesystem::path dir_;
};

TEST_F(UnitCalibrationIo, RoundTripKeepsEveryField) {
  const UnitCalibration u = sample();
  const auto path = dir_ / "unit.yaml";
  ASSERT_TRUE(writeUnitCalibration(path, u, "default"));
  // Whole or not at all: the file and nothing else (no temporary left beside it).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_),
                          std::filesystem::directory_iterator()),
            1);
  auto back = readUnitCalibration(path);
  ASSERT_TRUE(back) << back.error();
  ASSERT_EQ(back->cameras.size(), 2u);
  ASSERT_EQ(back->projectors.size(), 2u);
  auto same = [](const DeviceCalibration& a, const DeviceCalibration& b) {
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.calibrated, b.calibrated);
    EXPECT_EQ(a.model.size, b.model.size);
    if (!a.calibrated) return;
    for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(a.model.K.val[i], b.model.K.val[i]) << a.name;
    EXPECT_EQ(a.model.dist_count, b.model.dist_count);
    for (int i = 0; i < vision::kMaxDistortion; ++i)
      EXPECT_DOUBLE_EQ(a.model.dist[i], b.model.dist[i]) << a.name;
    for (int i = 0; i < 9; ++i)
      EXPECT_DOUBLE_EQ(a.world_to_device.R.val[i], b.world_to_device.R.val[i]) << a.name;
    for (int i = 0; i < 3; ++i)
      EXPECT_DOUBLE_EQ(a.world_to_device.T[i], b.world_to_device.T[i]) << a.name;
    EXPECT_DOUBLE_EQ(a.rms_px, b.rms_px);
  };
  for (std::size_t i = 0; i < 2; ++i) same(u.cameras[i], back->cameras[i]);
  for (std::size_t i = 0; i < 2; ++i) same(u.projectors[i], back->projectors[i]);
  EXPECT_FALSE(back->projectors[1].calibrated);
}

TEST_F(UnitCalibrationIo, PlainFileStorageReadsTheFile) {
  const auto path = dir_ / "unit.yaml";
  ASSERT_TRUE(writeUnitCalibration(path, sample(), "default"));
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["unit"]), "default");
  const cv::FileNode cam = fs["cameras"][1];
  EXPECT_EQ(static_cast<std::string>(cam["name"]), "cam_right");
  EXPECT_EQ(static_cast<int>(cam["image_width"]), 640);
  cv::Mat K, D, R, T;
  cam["camera_matrix"] >> K;
  cam["distortion_coefficients"] >> D;
  cam["R"] >> R;
  cam["T"] >> T;
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), 484.5);
  EXPECT_EQ(D.total(), 5u);
  EXPECT_EQ(R.size(), cv::Size(3, 3));
  EXPECT_DOUBLE_EQ(T.at<double>(2), 30.0);
  EXPECT_EQ(static_cast<int>(fs["projectors"][1]["calibrated"]), 0);
}

// Each message names the file, the field and what was expected (and the value when there is
// one).
void expectMessage(const std::expected<UnitCalibration, std::string>& r,
                   const std::filesystem::path& file, std::initializer_list<const char*> parts) {
  ASSERT_FALSE(r) << "accepted " << file;
  EXPECT_NE(r.error().find(file.string()), std::string::npos) << r.error();
  for (const char* p : parts) EXPECT_NE(r.error().find(p), std::string::npos) << r.error();
}

TEST_F(UnitCalibrationIo, BadFilesNameFileFieldValueAndExpectation) {
  expectMessage(readUnitCalibration(dir_ / "absent.yaml"), dir_ / "absent.yaml",
                {"cannot read", "expected"});
  {
    const auto p = write("garbage.yaml", "%YAML:1.0\n---\ncameras: [ {name: a\n");
    expectMessage(readUnitCalibration(p), p, {"YAML"});
  }
  {
    const auto p = edited("calibrated: 1", "calibrated: 2");
    expectMessage(readUnitCalibration(p), p,
                  {"cameras[0].calibrated", "value 2", "expected a whole number from 0 to 1"});
  }
  {
    const auto p = edited("image_width: 640", "image_width: -640");
    expectMessage(readUnitCalibration(p), p, {"cameras[0].image_width", "-640", "expected"});
  }
  {
    const auto p = edited("image_height: 480", "image_height: wide");
    expectMessage(readUnitCalibration(p), p, {"cameras[0].image_height", "'wide'", "expected"});
  }
  {
    // The first camera's T declared 1x3 instead of 3x1.
    const auto p = edited("T: !!opencv-matrix\n", "cols: 1", "cols: 3", "rows: 3", "rows: 1");
    expectMessage(readUnitCalibration(p), p, {"cameras[0].T", "1x3", "expected a 3x1"});
  }
  {
    // An integer element type: OpenCV would read 484.5 as 255 and the file would be used.
    const auto p = edited("camera_matrix: !!opencv-matrix\n", "dt: d", "dt: u", "", "");
    expectMessage(readUnitCalibration(p), p,
                  {"cameras[0].camera_matrix", "element type 'u'", "expected 'd' or 'f'"});
  }
  {
    // A rotation that is not one: the first entry of the first camera's R set to 2.
    const auto p = edited("R: !!opencv-matrix\n", "data: [ ", "data: [ 2., ", "", "");
    const auto r = readUnitCalibration(p);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().find("cameras[0].R"), std::string::npos) << r.error();
    EXPECT_NE(r.error().find(p.string()), std::string::npos) << r.error();
  }
  {
    UnitCalibration u = sample();
    u.cameras[0].world_to_device.R(0, 0) *= 2;
    auto w = writeUnitCalibration(dir_ / "not_rotation.yaml", u, "default");
    ASSERT_FALSE(w) << "wrote a non-rotation";
    EXPECT_NE(w.error().find("cam_left"), std::string::npos) << w.error();
    EXPECT_FALSE(std::filesystem::exists(dir_ / "not_rotation.yaml"));
  }
  {
    const auto p = edited("projectors:", "projector:");
    expectMessage(readUnitCalibration(p), p, {"'projectors'", "expected a list of devices"});
  }
  {
    const auto p = edited("name: cam_right", "nom: cam_right");
    expectMessage(readUnitCalibration(p), p, {"cameras[1].name", "expected the device's name"});
  }
  {
    const auto p = edited("rms: ", "rmss: ");
    expectMessage(readUnitCalibration(p), p, {"cameras[0].rms", "expected"});
  }
}

}  // namespace
}  // namespace procam::unit
