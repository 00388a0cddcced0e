// The console page in Debian's headless Chromium against a running simulated unit: the page
// loads, draws the slot timeline, the latency histogram and a camera picture (checked in the DOM
// it leaves, and a screenshot saved as an artefact), and a test-pattern action started from the
// page reaches the next frame of the simulated projector of the job's unit (unit::SimUnit: what
// the office's light transport shows). Skips (77) without chromium.
#include <chrono>
#include <filesystem>
#include <regex>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "firmware_host/console/console_server.hpp"
#include "firmware_host/sim_job/sim_unit_console.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::console {
namespace {

namespace fs = std::filesystem;
constexpr const char* kToken = "browser-token-0007";

std::string findChromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return {};
}

// The value of attribute `attr` on the element whose id is `id`, from Chromium's serialised DOM.
std::string attribute(const std::string& dom, const std::string& id, const std::string& attr) {
  const auto at = dom.find("id=\"" + id + "\"");
  if (at == std::string::npos) return {};
  const auto open = dom.rfind('<', at);
  const auto close = dom.find('>', at);
  const std::string tag = dom.substr(open, close - open);
  std::smatch m;
  if (std::regex_search(tag, m, std::regex(" " + attr + "=\"([^\"]*)\""))) return m[1];
  return {};
}

TEST(ConsoleBrowser, PageDrawsTheUnitAndItsTestPatternReachesTheProjector) {
  const std::string chromium = findChromium();
  PROCAM_SKIP_WITHOUT(!chromium.empty(), "chromium is not installed");
  const auto src = test::sourceDir();
  auto sim = unit::SimUnit::create((src / "hw/units/default.yaml").string(),
                                   (src / "hw/installations/office1998.yaml").string());
  ASSERT_TRUE(sim) << sim.error();
  auto unit = SimUnitConsole::create(**sim);
  ASSERT_TRUE(unit) << unit.error();
  (*unit)->start();
  ServerOptions o;
  o.port = 0;
  o.token = kToken;
  auto server = ConsoleServer::start(**unit, o);
  ASSERT_TRUE(server) << server.error();
  for (int i = 0; i < 3000 && !(*unit)->image(ImageKind::Capture, 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE((*unit)->image(ImageKind::Capture, 0)) << "the simulated unit made no capture";
  // And the diagnostics task has fed the console at least once (wakes in the histogram).
  for (int i = 0; i < 6000 && (*unit)->latency().count == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT((*unit)->latency().count, 0u) << "the diagnostics task never ran";

  const std::string base = "http://127.0.0.1:" + std::to_string((*server)->port()) +
                           "/?token=" + kToken + "&who=browser-test";
  const fs::path out_dir = CONSOLE_ARTEFACT_DIR;
  const fs::path profile = out_dir / "console_chromium_profile";
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --no-first-run "
      "--disable-extensions --user-data-dir=" +
      profile.string() + " --virtual-time-budget=20000 --window-size=1280,2600 ";

  // Load the page with one action named in its address: it goes through the page's own action
  // path (the same as the buttons), token and all.
  const std::string url = base + "#action=test_pattern&projector=2&pattern=grid";
  auto dom =
      test::runCommand("timeout 120 " + chromium + flags + "--dump-dom '" + url + "' 2>/dev/null");
  ASSERT_EQ(dom.exit_code, 0) << dom.out.substr(0, 2000);
  const std::string& d = dom.out;
  EXPECT_NE(d.find("data-ready=\"1\""), std::string::npos) << "the page never finished drawing";

  // The timeline: 5 projectors x 24 slots, and the triggers of the frame it shows.
  EXPECT_EQ(attribute(d, "timeline", "data-cells"), "120");
  const std::string shown_frame = attribute(d, "timeline", "data-frame");
  ASSERT_FALSE(shown_frame.empty());
  const auto plan = (*unit)->plan();
  const auto& fp = plan.frames.at(std::stoul(shown_frame));
  EXPECT_GT(fp.triggers.size(), 0u) << "the page opens on a frame with triggers";
  EXPECT_EQ(attribute(d, "timeline", "data-triggers"), std::to_string(fp.triggers.size()));
  std::size_t slot_rects = 0;
  for (auto at = d.find("class=\"slot\""); at != std::string::npos;
       at = d.find("class=\"slot\"", at + 1))
    ++slot_rects;
  EXPECT_EQ(slot_rects, 120u);

  // The histogram: as many bars as the unit's histogram has non-empty buckets (at least one).
  const std::string bars = attribute(d, "latency", "data-bars");
  ASSERT_FALSE(bars.empty());
  EXPECT_GE(std::stoi(bars), 1);
  EXPECT_NE(attribute(d, "latency", "data-p99"), "");

  // A camera picture decoded by the browser; depth has none yet and says so.
  EXPECT_EQ(attribute(d, "pic-capture-0", "data-state"), "loaded");
  EXPECT_EQ(attribute(d, "pic-capture-1", "data-state"), "loaded");
  EXPECT_EQ(attribute(d, "pic-depth-0", "data-state"), "none");
  EXPECT_NE(d.find("no depth image for camera 0 yet"), std::string::npos);

  // The action answered 200 and the simulated projector shows the grid from the next frame on.
  EXPECT_EQ(attribute(d, "action-result", "data-status"), "200");
  for (int i = 0; i < 6000 && !(*unit)->patternShown(2); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE((*unit)->patternShown(2));
  // The grid in every display plane of the frame the light transport shows, dark between lines.
  const ShownPattern shown = *(*unit)->patternShown(2);
  ASSERT_EQ(shown.words.size(), cv::Size(800, 600));
  std::uint32_t display = 0;
  const auto& slots = plan.frame(shown.frame).projectors[2];
  for (std::size_t k = 0; k < slots.size(); ++k)
    if (slots[k].role == sched::SlotRole::Display) display |= 1u << k;
  ASSERT_NE(display, 0u);
  auto lit = [&](int x, int y) {
    return static_cast<std::uint32_t>(shown.words.at<std::int32_t>(y, x)) & display;
  };
  EXPECT_EQ(lit(50, 17), display) << "a grid line (every 50 px)";
  EXPECT_EQ(lit(17, 50), display) << "a grid line (every 50 px)";
  EXPECT_EQ(lit(25, 25), 0u) << "between the lines";
  const auto log = (*server)->actionLog();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().who, "browser-test");
  EXPECT_EQ(log.back().args.at("pattern"), "grid");

  // The screenshot artefact (no action in this address: a second load must not act again).
  const fs::path shot = out_dir / "console_screenshot.png";
  fs::remove(shot);
  auto s = test::runCommand("timeout 120 " + chromium + flags + "--screenshot=" + shot.string() +
                            " '" + base + "' 2>&1");
  ASSERT_EQ(s.exit_code, 0) << s.out.substr(0, 2000);
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot;
  EXPECT_EQ(img.cols, 1280);
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0], 10.0) << "the screenshot shows a drawn page, not a blank one";
  EXPECT_EQ((*server)->actionLog().size(), log.size());
  std::printf("console screenshot: %s\n", shot.string().c_str());
  (*server)->stop();
  (*unit)->stop();
}

}  // namespace
}  // namespace procam::console
