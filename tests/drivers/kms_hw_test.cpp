// A real KMS output: present 120 packed frames through dumb buffers and 120 through EGL, and check
// that presentation times step by the refresh period. Connector and mode from PROCAM_TEST_KMS
// ("HDMI-A-1" or "HDMI-A-1:912x1140"); default: the first connected connector. Skips (exit 77)
// without /dev/dri/card* or a connected connector.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "drivers/kms_egl_output.hpp"
#include "drivers/kms_scanout.hpp"

namespace procam::drivers {
namespace {

KmsConfig configFromEnv() {
  KmsConfig c;
  if (const char* v = std::getenv("PROCAM_TEST_KMS")) {
    const std::string s(v);
    const auto colon = s.find(':');
    c.connector = s.substr(0, colon);
    if (colon != std::string::npos) c.mode = s.substr(colon + 1);
  }
  return c;
}

bool anyCard() {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec))
    if (e.path().filename().string().rfind("card", 0) == 0) return true;
  return false;
}

void checkCadence(Scanout& s) {
  std::vector<std::uint8_t> frame(std::size_t{s.width()} * s.height() * 3);
  const PackedFrameView view{s.width(), s.height(), s.width() * 3, frame};
  std::vector<Presented> shown;
  for (int i = 0; i < 120; ++i) {
    std::fill(frame.begin(), frame.end(), static_cast<std::uint8_t>(i));
    auto p = s.present(view, sched::Nanos(1'000'000'000));
    ASSERT_TRUE(p.has_value()) << p.error().message;
    shown.push_back(*p);
  }
  const double period = 1e9 / s.refreshHz();
  int late = 0;
  for (std::size_t i = 2; i < shown.size(); ++i) {
    const double dt = static_cast<double>((shown[i].at - shown[i - 1].at).count());
    if (dt > 1.5 * period) ++late;
    EXPECT_GT(dt, 0.5 * period);
  }
  std::printf("%s: %.3f Hz, %d of 118 flips missed a vblank\n", s.describe().c_str(), s.refreshHz(),
              late);
}

TEST(KmsHardware, DumbBufferCadence) {
  if (!anyCard()) GTEST_SKIP() << "no /dev/dri/card*";
  auto s = KmsScanout::open(configFromEnv());
  if (!s && s.error().code == ErrorCode::NotFound) GTEST_SKIP() << s.error().message;
  ASSERT_TRUE(s.has_value()) << s.error().message;
  checkCadence(**s);
}

TEST(KmsHardware, EglCadence) {
  if (!anyCard()) GTEST_SKIP() << "no /dev/dri/card*";
  auto s = KmsEglOutput::open(configFromEnv());
  if (!s && s.error().code == ErrorCode::NotFound) GTEST_SKIP() << s.error().message;
  ASSERT_TRUE(s.has_value()) << s.error().message;
  checkCadence(**s);
}

}  // namespace
}  // namespace procam::drivers
