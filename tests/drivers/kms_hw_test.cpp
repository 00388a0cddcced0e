// A real KMS output: present 120 packed frames through dumb buffers and 120 through EGL. Each
// flip must complete on a vblank of its own, later than the last one's (the display's vblank
// counter rises by at least one per flip), stamped on CLOCK_MONOTONIC no earlier than it was
// asked for, and counted by the scanout once. How many flips missed a vblank, and the mean time
// per vblank, are printed as figures, not held: they measure this host's scheduling.
// Connector and mode from PROCAM_TEST_KMS ("HDMI-A-1" or "HDMI-A-1:912x1140"), a display the
// tester says is connected (its absence fails); default: the first connected connector. Skips
// (exit 77) only without /dev/dri/card* or without any connected connector; a card that exists
// but cannot be opened fails.
#include <gtest/gtest.h>
#include <time.h>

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

// Why the test cannot run here, or "" when a display is there to test. A card that does not
// open is a failure (recorded), not a reason.
std::string absence() {
  if (std::getenv("PROCAM_TEST_KMS") != nullptr) return "";  // named: open() must find it
  std::vector<std::string> problems;
  const std::vector<KmsConnectorInfo> connectors = listKmsConnectors(&problems);
  for (const auto& p : problems) ADD_FAILURE() << "a KMS card exists but does not open: " << p;
  if (!problems.empty()) return "";
  std::error_code ec;
  bool any_card = false;
  for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec))
    any_card = any_card || e.path().filename().string().rfind("card", 0) == 0;
  if (!any_card) return "no /dev/dri/card*";
  for (const auto& c : connectors)
    if (c.connected) return "";
  return "no connected connector on any /dev/dri/card*";
}

std::int64_t monotonicNanos() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void checkFlips(Scanout& s) {
  std::vector<std::uint8_t> frame(std::size_t{s.width()} * s.height() * 3);
  const PackedFrameView view{s.width(), s.height(), s.width() * 3, frame};
  constexpr int kFrames = 120;
  std::vector<Presented> shown;
  for (int i = 0; i < kFrames; ++i) {
    std::fill(frame.begin(), frame.end(), static_cast<std::uint8_t>(i));
    // Vblank times come in whole microseconds: compare with the request's microsecond.
    const std::int64_t asked_us = monotonicNanos() / 1000;
    auto p = s.present(view, sched::Nanos(1'000'000'000));
    ASSERT_TRUE(p.has_value()) << p.error().message;
    EXPECT_EQ(p->frame, static_cast<std::uint64_t>(i)) << s.describe();
    EXPECT_GE(sched::toNanos(p->at) / 1000, asked_us)
        << s.describe() << ": frame " << i << " stamped before it was presented";
    shown.push_back(*p);
  }
  int missed = 0;
  for (std::size_t i = 1; i < shown.size(); ++i) {
    // Unsigned difference: the 32-bit counter may wrap during the run.
    const std::uint32_t step = shown[i].vblank - shown[i - 1].vblank;
    EXPECT_GE(step, 1u) << s.describe() << ": flips " << i - 1 << " and " << i
                        << " on the same vblank " << shown[i].vblank;
    EXPECT_LT(step, 1u << 31) << s.describe() << ": vblank counter went back at flip " << i;
    EXPECT_GT(shown[i].at, shown[i - 1].at) << s.describe() << ": flip " << i;
    if (step > 1) ++missed;
  }
  const std::uint32_t vblanks = shown.back().vblank - shown.front().vblank;
  std::printf(
      "%s: %.3f Hz mode; %d of %d flips missed a vblank; %u vblanks, %.1f us each\n",
      s.describe().c_str(), s.refreshHz(), missed, kFrames - 1, vblanks,
      vblanks ? static_cast<double>((shown.back().at - shown.front().at).count()) / 1e3 / vblanks
              : 0.0);
}

TEST(KmsHardware, DumbBufferFlipsEachOnItsOwnVblank) {
  if (const std::string why = absence(); !why.empty()) GTEST_SKIP() << why;
  if (HasFailure()) return;
  auto s = KmsScanout::open(configFromEnv());
  ASSERT_TRUE(s.has_value()) << s.error().message;
  checkFlips(**s);
}

TEST(KmsHardware, EglFlipsEachOnItsOwnVblank) {
  if (const std::string why = absence(); !why.empty()) GTEST_SKIP() << why;
  if (HasFailure()) return;
  auto s = KmsEglOutput::open(configFromEnv());
  ASSERT_TRUE(s.has_value()) << s.error().message;
  checkFlips(**s);
}

}  // namespace
}  // namespace procam::drivers
