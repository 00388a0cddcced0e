// procam calibrate / procam scan run as a user runs them on the shared sample (five board poses,
// docs/calibration.md): the files they write, the figures they print against the issue's bounds
// and the shipped calibration, and bad input (exit 2, one message naming the problem, nothing
// written).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"
#include "vision/calib_io.hpp"
#include "vision/map_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

const char* const kCode = "--layout opencv --proj 2048x1536 --step 2";

test::CommandResult procam(const std::string& args) {
  return test::runCommand(std::string(PROCAM_BIN) + " " + args);
}

int lineCount(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// Everything a run left in a folder (temporaries included).
std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename());
  return names;
}

// The shared sample and a calibration made once by `procam calibrate` for all tests.
class CalibCliTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto shared = test::sharedDir();
    if (!shared) return;
    sample_ = *shared / "datasets/procam-calibration-sample";
    // Only an absent sample skips: `procam calibrate` must fail on a damaged one.
    if (!fs::exists(sample_)) return;
    root_ = fs::temp_directory_path() / ("procam_calib_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "out");
    std::string dirs;
    for (int i = 0; i < 5; ++i) dirs += " " + (sample_ / ("capture_" + std::to_string(i))).string();
    calibrate_ =
        procam("calibrate --captures" + dirs + " " + kCode + " --board chess:9x7:75 --report " +
               (root_ / "report").string() + " --out " + (root_ / "calib.yml").string());
  }
  static void TearDownTestSuite() {
    if (!root_.empty()) fs::remove_all(root_);
  }
  void SetUp() override {
    PROCAM_SKIP_WITHOUT(!root_.empty(), "no ../shared datasets");
    // Each test writes into an empty folder, so "nothing written" is checkable.
    fs::remove_all(root_ / "out");
    fs::create_directories(root_ / "out");
  }
  static std::string out(const std::string& name) { return (root_ / "out" / name).string(); }
  static std::string capture(int i) {
    return (sample_ / ("capture_" + std::to_string(i))).string();
  }
  void expectBadInput(const test::CommandResult& r, const std::string& names) const {
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(lineCount(r.out), 1) << "expected one message, got:\n" << r.out;
    EXPECT_NE(r.out.find(names), std::string::npos) << "message should name " << names << ":\n"
                                                    << r.out;
    EXPECT_TRUE(filesIn(root_ / "out").empty()) << "a failed run wrote something";
  }
  // A value the option's parser refuses: its one line, then the parser's "(see PROG --help)".
  void expectBadValue(const test::CommandResult& r, const std::string& names) const {
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(lineCount(r.out), 2) << "expected one message and the hint, got:\n" << r.out;
    EXPECT_NE(r.out.find(names), std::string::npos) << "message should name " << names << ":\n"
                                                    << r.out;
    EXPECT_NE(r.out.find("\n(see procam "), std::string::npos) << r.out;
    EXPECT_TRUE(filesIn(root_ / "out").empty()) << "a failed run wrote something";
  }

  static inline fs::path sample_, root_;
  static inline test::CommandResult calibrate_;
};

TEST_F(CalibCliTest, CalibrateWritesARigWithThePublishedFigures) {
  ASSERT_EQ(calibrate_.exit_code, 0) << calibrate_.out;
  auto rig = readRigCalibration(root_ / "calib.yml");
  ASSERT_TRUE(rig) << rig.error();
  // `procam calibrate` decodes integer codes: docs/calibration.md's integer column (camera RMS
  // 0.299 px, projector alone 0.767 px, joint 0.762 px; camera focal lengths within 0.3 % of
  // the shipped file, the projector's -4.4 / -2.7 %), each held at 1.5 times as
  // calib_projector_data_test holds them, the projector's at its 5 %.
  std::printf("rms camera %.4f projector %.4f joint %.4f px\n", rig->camera_rms_px,
              rig->projector_rms_px, rig->joint_rms_px);
  EXPECT_LE(rig->camera_rms_px, 1.5 * 0.299);
  EXPECT_LE(rig->projector_rms_px, 1.5 * 0.767);
  EXPECT_LE(rig->joint_rms_px, 1.5 * 0.762);
  EXPECT_EQ(rig->camera.size, cv::Size(1280, 1024));
  EXPECT_EQ(rig->projector.size, cv::Size(2048, 1536));
  auto shipped = readRigCalibration(sample_ / "calibration_result.xml");
  ASSERT_TRUE(shipped) << shipped.error();
  auto focal = [](const char* what, const CameraModel& got, const CameraModel& ref,
                  double fraction) {
    const double fx = got.fx() / ref.fx() - 1, fy = got.fy() / ref.fy() - 1;
    std::printf("%s focal lengths %+.3f / %+.3f %% of the shipped file's\n", what, 100 * fx,
                100 * fy);
    EXPECT_LE(std::abs(fx), fraction) << what;
    EXPECT_LE(std::abs(fy), fraction) << what;
  };
  focal("camera", rig->camera, shipped->camera, 1.5 * 0.003);
  focal("projector", rig->projector, shipped->projector, 0.05);
  // The printed totals are the file's.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      calibrate_.out, m, std::regex(R"(total RMS: camera ([0-9.]+) px, projector ([0-9.]+))")))
      << calibrate_.out;
  EXPECT_NEAR(std::stod(m[1]), rig->camera_rms_px, 1e-4);
  EXPECT_NEAR(std::stod(m[2]), rig->projector_rms_px, 1e-4);
  // One line per view.
  for (int i = 0; i < 5; ++i)
    EXPECT_NE(calibrate_.out.find("capture_" + std::to_string(i) + " "), std::string::npos);
}

TEST_F(CalibCliTest, CalibrateReportsEveryViewAsAPng) {
  ASSERT_EQ(calibrate_.exit_code, 0) << calibrate_.out;
  for (int i = 0; i < 5; ++i) {
    const fs::path png = root_ / "report" / ("capture_" + std::to_string(i) + ".png");
    const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << png;
    EXPECT_EQ(img.size(), cv::Size(1280, 1024));
    // The decoded board area is tinted blue and the corners are marked green: both are there.
    std::vector<cv::Mat> ch;
    cv::split(img, ch);
    const cv::Mat blueish = (ch[0] > ch[2] + 40);
    const cv::Mat green = (ch[1] > 180) & (ch[0] < 80) & (ch[2] < 80);
    EXPECT_GT(cv::countNonZero(blueish), img.total() / 20) << png;
    EXPECT_GT(cv::countNonZero(green), 54 * 4) << png;  // 54 corners, a ring each
  }
}

TEST_F(CalibCliTest, ScanWritesCloudDepthAndPreviewThatAgree) {
  const std::string calib = (sample_ / "calibration_result.xml").string();
  const auto r = procam("scan --calib " + calib + " --images " + capture(1) + " " + kCode +
                        " --subpixel --out " + out("cloud.ply") + " --depth " + out("depth.tiff") +
                        " --points " + out("points.tiff") + " --depth-png " + out("depth.png"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto depth = readMap(out("depth.tiff"));
  ASSERT_TRUE(depth) << depth.error();
  const cv::Mat points = cv::imread(out("points.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(points.type(), CV_32FC3);
  ASSERT_EQ(points.size(), cv::Size(1280, 1024));
  // The depth file is the Z of the point map; the PLY holds exactly the valid points.
  std::size_t valid = 0;
  std::vector<float> z;
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x) {
      const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
      const float d = depth->at<float>(y, x);
      if (!std::isfinite(p[2])) {
        ASSERT_FALSE(std::isfinite(d)) << x << "," << y;
        continue;
      }
      ASSERT_EQ(d, p[2]) << x << "," << y;
      ++valid;
      z.push_back(p[2]);
    }
  std::ifstream ply(out("cloud.ply"), std::ios::binary);
  std::string line, header;
  std::size_t vertices = 0;
  while (std::getline(ply, line) && line != "end_header") {
    header += line + "\n";
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  }
  EXPECT_EQ(vertices, valid);
  EXPECT_NE(header.find("property float ray_gap"), std::string::npos) << header;
  EXPECT_NE(r.out.find(std::to_string(valid) + " points"), std::string::npos) << r.out;
  // The board stands 3.0-3.7 m from the camera (docs/calibration.md): the median point is there.
  ASSERT_GT(valid, points.total() / 10);
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  EXPECT_GT(z[z.size() / 2], 2800.0f);
  EXPECT_LT(z[z.size() / 2], 3900.0f);
  // The preview: camera size, black exactly where there is no point, coloured elsewhere.
  const cv::Mat png = cv::imread(out("depth.png"), cv::IMREAD_COLOR);
  ASSERT_EQ(png.size(), points.size());
  // (The turbo colour map has no black.)
  std::size_t black_invalid = 0, invalid = 0, coloured_valid = 0, valid_here = 0;
  for (int y = 100; y < png.rows; ++y)  // below the legend line
    for (int x = 0; x < png.cols; ++x) {
      const bool black = png.at<cv::Vec3b>(y, x) == cv::Vec3b(0, 0, 0);
      if (std::isfinite(points.at<cv::Vec3f>(y, x)[2])) {
        ++valid_here;
        coloured_valid += !black;
      } else {
        ++invalid;
        black_invalid += black;
      }
    }
  EXPECT_EQ(black_invalid, invalid);
  EXPECT_EQ(coloured_valid, valid_here);
}

TEST_F(CalibCliTest, ScanWithTheNewCalibrationGivesAFlatBoard) {
  ASSERT_EQ(calibrate_.exit_code, 0) << calibrate_.out;
  const auto r =
      procam("scan --calib " + (root_ / "calib.yml").string() + " --images " + capture(2) + " " +
             kCode + " --subpixel --out " + out("c.ply") + " --points " + out("p.tiff"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const cv::Mat points = cv::imread(out("p.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(points.type(), CV_32FC3);
  // The points inside the board's inner corners (detected here in the white frame) lie on a
  // plane: docs/calibration.md's 0.49 mm in sample (capture_2 is one of the calibration's
  // poses), held at 1.5 times.
  auto files = listImages(capture(2));
  ASSERT_TRUE(files);
  const cv::Mat white = cv::imread((*files)[40].string(), cv::IMREAD_GRAYSCALE);
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(cv::findChessboardCornersSB(white, {9, 7}, corners));
  std::vector<cv::Point> hull;
  std::vector<cv::Point> pts(corners.begin(), corners.end());
  cv::convexHull(pts, hull);
  cv::Mat inside(points.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(inside, hull, cv::Scalar(255));
  std::vector<cv::Vec3d> on;
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x)
      if (inside.at<std::uint8_t>(y, x) && std::isfinite(points.at<cv::Vec3f>(y, x)[2]))
        on.emplace_back(points.at<cv::Vec3f>(y, x));
  ASSERT_GT(on.size(), 10000u);
  cv::Mat A(static_cast<int>(on.size()), 3, CV_64F);
  cv::Vec3d mean(0, 0, 0);
  for (const auto& p : on) mean += p;
  mean /= static_cast<double>(on.size());
  for (int i = 0; i < A.rows; ++i)
    for (int k = 0; k < 3; ++k) A.at<double>(i, k) = on[static_cast<std::size_t>(i)][k] - mean[k];
  cv::Mat w, u, vt;
  cv::SVD::compute(A, w, u, vt, cv::SVD::NO_UV | cv::SVD::FULL_UV);
  const double rms = w.at<double>(2) / std::sqrt(static_cast<double>(on.size()));
  std::printf("capture_2 with procam's calibration: plate RMS %.3f mm over %zu points\n", rms,
              on.size());
  EXPECT_LE(rms, 1.5 * 0.49) << "plate RMS " << rms << " mm";
}

TEST_F(CalibCliTest, CalibrateRefusesAFolderWithTheWrongImageCount) {
  const fs::path few = root_ / "few";
  fs::remove_all(few);
  fs::create_directories(few);
  auto files = listImages(capture(0));
  ASSERT_TRUE(files);
  for (int i = 0; i < 10; ++i) fs::copy((*files)[static_cast<std::size_t>(i)], few);
  const auto r =
      procam("calibrate --captures " + capture(0) + " " + few.string() + " " + capture(1) + " " +
             kCode + " --board chess:9x7:75 --out " + out("calib.yml"));
  fs::remove_all(few);
  expectBadInput(r, few.string() + ": 10 images, expected 42");
}

TEST_F(CalibCliTest, CalibrateRefusesBadOptions) {
  const std::string dirs = capture(0) + " " + capture(1) + " " + capture(2);
  expectBadInput(procam("calibrate --captures " + dirs + " " + kCode + " --board chess:9x7 --out " +
                        out("calib.yml")),
                 "chess:9x7");
  expectBadInput(procam("calibrate --captures " + dirs + " --layout opencv --step 2 " +
                        "--board chess:9x7:75 --out " + out("calib.yml")),
                 "--proj");
  expectBadValue(procam("calibrate --captures " + dirs + " " + kCode +
                        " --board chess:9x7:75 --sample 0 --out " + out("calib.yml")),
                 "--sample '0'");
  expectBadInput(procam("calibrate --captures " + dirs + " " + kCode + " --board chess:9x7:75" +
                        " --report " + out("missing/report") + " --out " + out("calib.yml")),
                 "--report");
}

TEST_F(CalibCliTest, ScanRefusesImagesOfAnotherSize) {
  // The pose's captures at half size: right count, wrong size for the calibration's camera.
  const fs::path small = root_ / "small";
  fs::remove_all(small);
  fs::create_directories(small);
  auto files = listImages(capture(0));
  ASSERT_TRUE(files);
  for (const auto& f : *files) {
    cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE), half;
    cv::resize(img, half, {640, 512}, 0, 0, cv::INTER_AREA);
    cv::imwrite((small / f.filename()).string(), half);
  }
  const auto r = procam("scan --calib " + (sample_ / "calibration_result.xml").string() +
                        " --images " + small.string() + " " + kCode + " --out " + out("cloud.ply") +
                        " --depth " + out("depth.tiff"));
  fs::remove_all(small);
  expectBadInput(r, "640x512");
  EXPECT_NE(r.out.find("1280x1024"), std::string::npos) << r.out;
}

// The numbers a calibration used and reached, beside it, in YAML that OpenCV reads back.
TEST_F(CalibCliTest, CalibrateWritesItsNumbersBesideTheCalibration) {
  ASSERT_EQ(calibrate_.exit_code, 0) << calibrate_.out;
  cv::FileStorage fs((root_ / "calib.calibrate.yml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened()) << calibrate_.out;
  EXPECT_EQ(static_cast<std::string>(fs["command"]), "calibrate");
  EXPECT_EQ(static_cast<int>(fs["views"]), 5);
  EXPECT_EQ(static_cast<int>(fs["step"]), 2);
  EXPECT_EQ(static_cast<int>(fs["bits_cols"]), 10);
  EXPECT_EQ(static_cast<std::string>(fs["decision"]), "auto");
  EXPECT_EQ(static_cast<double>(fs["black_threshold"]), 40.0);
  const auto rig = readRigCalibration(root_ / "calib.yml");
  ASSERT_TRUE(rig) << rig.error();
  EXPECT_EQ(static_cast<double>(fs["joint_rms_px"]), rig->joint_rms_px);
  for (int v = 0; v < 5; ++v) {
    const double f = fs["valid_fraction_" + std::to_string(v)];
    EXPECT_GT(f, 0.05) << v;
    EXPECT_LT(f, 1.0) << v;
  }
}

// A column-only code (the LightCrafter rig's white, black and column bits; here the sample's
// column patterns, with the complements and the row frames skipped by the layout) triangulates
// by columns without being told, takes decode's threshold options, and writes what it used
// beside the cloud. Asking for ray-ray on it is refused, naming what the code has.
TEST_F(CalibCliTest, ScanOfAColumnOnlyCodePicksItsAxisAndWritesItsNumbers) {
  std::string layout = "cols:pairs-skip";
  for (int i = 0; i < 20; ++i) layout += ",skip";
  layout += ",white,black";
  const std::string args = " --calib " + (sample_ / "calibration_result.xml").string() +
                           " --images " + capture(1) + " --layout " + layout +
                           " --axes cols --bits 10 --proj 2048x1536 --step 2 "
                           "--black-threshold 30 --white-threshold 8";
  const auto r = procam("scan" + args + " --out " + out("c.ply") + " --depth " + out("d.tiff"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("triangulated cols"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("black threshold 30, white threshold 8"), std::string::npos) << r.out;
  cv::FileStorage fs(out("c.scan.yml"), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened()) << r.out;
  EXPECT_EQ(static_cast<std::string>(fs["triangulate"]), "cols");
  EXPECT_EQ(static_cast<std::string>(fs["layout"]), layout);
  EXPECT_EQ(static_cast<int>(fs["frames"]), 42);
  EXPECT_EQ(static_cast<int>(fs["bits_cols"]), 10);
  EXPECT_EQ(static_cast<int>(fs["bits_rows"]), 0);
  EXPECT_EQ(static_cast<int>(fs["step"]), 2);
  EXPECT_EQ(static_cast<double>(fs["black_threshold"]), 30.0);
  EXPECT_EQ(static_cast<double>(fs["white_threshold"]), 8.0);
  EXPECT_EQ(static_cast<std::string>(fs["decision"]), "auto");
  EXPECT_TRUE(fs["median_ray_gap_mm"].empty());  // no ray gap without a second axis
  for (const char* t : {"read_ms", "decode_ms", "triangulation_ms", "total_ms"})
    EXPECT_GT(static_cast<double>(fs[t]), 0.0) << t;
  // The depth map holds as many points as the summary counts, on the board 2.8-3.9 m away.
  auto depth = readMap(out("d.tiff"));
  ASSERT_TRUE(depth) << depth.error();
  std::vector<float> z;
  for (auto it = depth->begin<float>(); it != depth->end<float>(); ++it)
    if (std::isfinite(*it)) z.push_back(*it);
  EXPECT_EQ(static_cast<int>(z.size()), static_cast<int>(fs["points"]));
  // Every decoded pixel but the few whose ray meets its column's surface behind a device.
  EXPECT_GE(static_cast<int>(fs["valid_pixels"]), static_cast<int>(z.size()));
  EXPECT_GT(static_cast<double>(z.size()), 0.99 * static_cast<int>(fs["valid_pixels"]));
  ASSERT_GT(z.size(), depth->total() / 10);
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  EXPECT_GT(z[z.size() / 2], 2800.0f);
  EXPECT_LT(z[z.size() / 2], 3900.0f);

  fs::remove_all(root_ / "out");
  fs::create_directories(root_ / "out");
  const auto both = procam("scan" + args + " --triangulate both --out " + out("c.ply"));
  expectBadInput(both, "--triangulate both needs columns and rows, but the code has only columns");
  EXPECT_NE(both.out.find("expected --triangulate cols"), std::string::npos) << both.out;
  EXPECT_TRUE(filesIn(root_ / "out").empty());
}

TEST_F(CalibCliTest, ScanRefusesABrokenCalibrationAndBadOptions) {
  // A camera matrix with NaN: the message names the file and the field.
  const fs::path bad = root_ / "bad.yml";
  {
    std::ifstream in(root_ / "calib.yml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(text.empty()) << "calibrate did not write calib.yml";
    const auto at = text.find("data: [ ");
    ASSERT_NE(at, std::string::npos) << text;
    const auto end = text.find(',', at);
    text.replace(at + 8, end - at - 8, ".nan");
    std::ofstream(bad) << text;
  }
  const std::string images = " --images " + capture(0) + " " + kCode;
  auto r = procam("scan --calib " + bad.string() + images + " --out " + out("cloud.ply"));
  expectBadInput(r, bad.string());
  EXPECT_NE(r.out.find("camera_matrix"), std::string::npos) << r.out;
  const std::string calib = " --calib " + (sample_ / "calibration_result.xml").string();
  expectBadValue(procam("scan" + calib + images + " --triangulate depth --out " + out("c.ply")),
                 "--triangulate 'depth'");
  expectBadInput(procam("scan" + calib + " --images " + capture(0) +
                        " --layout opencv --step 2 --out " + out("c.ply")),
                 "--proj");
  expectBadInput(procam("scan" + calib + images + " --out " + out("no/such/c.ply")), "no/such");
  expectBadInput(procam("scan" + calib + images + " --out " + out("c.ply") + " --depth-png " +
                        out("no/d.png")),
                 "out/no");
}

// The format follows the extension (a float depth map asked for as .png was written as 8-bit),
// and a scan's files appear together or not at all: a picture that cannot be put in place
// leaves no cloud and no depth map behind.
TEST_F(CalibCliTest, ScanOutputsFollowTheirExtensionsAndAppearTogether) {
  const std::string args = " --calib " + (sample_ / "calibration_result.xml").string() +
                           " --images " + capture(0) + " " + kCode;
  auto r = procam("scan" + args + " --out " + out("c.ply") + " --depth " + out("d.png"));
  expectBadInput(r, "--depth '" + out("d.png") + "': extension '.png'");
  EXPECT_NE(r.out.find("expected .tif or .tiff (a 32-bit float TIFF)"), std::string::npos) << r.out;
  expectBadInput(procam("scan" + args + " --out " + out("c.txt")), "--out '" + out("c.txt"));

  const fs::path dir = root_ / "together";
  fs::remove_all(dir);
  fs::create_directories(dir / "preview.png");  // a folder where the picture should go
  std::ofstream(dir / "preview.png" / "keep") << "x";
  r = procam("scan" + args + " --out " + (dir / "c.ply").string() + " --depth " +
             (dir / "d.tiff").string() + " --depth-png " + (dir / "preview.png").string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("preview.png"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no output was changed"), std::string::npos) << r.out;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"preview.png"}) << r.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace procam::vision
