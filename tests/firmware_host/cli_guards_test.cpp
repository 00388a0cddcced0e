// What every program's main relies on (firmware_host/cli/guarded_main.hpp, output_paths.hpp):
// escaped exceptions become one line and the exit code of their cause, std::terminate exits
// instead of aborting, and outputs that are inputs are found by any path.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>
#include <thread>

#include <opencv2/core.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/guarded_main.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "tests/support/temp_dir.hpp"

namespace procam::cli {
namespace {

namespace fs = std::filesystem;

template <class E>
Escaped escaped(const E& e) {
  return describeEscaped(std::make_exception_ptr(e));
}

TEST(GuardedMain, TheCauseChoosesTheExitCode) {
  // The input's doing: 2.
  const auto cv_error =
      escaped(cv::Exception(cv::Error::StsBadArg, "raw OpenCV words", "resize", "file.cpp", 1));
  EXPECT_EQ(cv_error.exit_code, kExitBadInput);
  EXPECT_NE(cv_error.message.find("resize"), std::string::npos) << cv_error.message;
  EXPECT_EQ(cv_error.message.find("raw OpenCV words"), std::string::npos) << cv_error.message;
  EXPECT_EQ(escaped(std::length_error("vector")).exit_code, kExitBadInput);
  // The machine's: 1.
  EXPECT_EQ(escaped(std::bad_alloc()).exit_code, kExitFailure);
  EXPECT_EQ(escaped(cv::Exception(cv::Error::StsNoMem, "", "", "", 0)).exit_code, kExitFailure);
  EXPECT_EQ(
      escaped(fs::filesystem_error("x", "/p", std::make_error_code(std::errc::io_error))).exit_code,
      kExitFailure);
  EXPECT_EQ(escaped(std::runtime_error("x")).exit_code, kExitFailure);
  for (const auto& e : {cv_error, escaped(std::bad_alloc()), escaped(std::runtime_error("x"))}) {
    EXPECT_EQ(e.message.rfind("stopped: ", 0), 0u) << e.message;
    EXPECT_NE(e.message.find(": expected "), std::string::npos) << e.message;
  }
}

TEST(GuardedMain, ReturnsTheBodysCodeOrTheEscapedOne) {
  EXPECT_EQ(guardedMain("p", [] { return 0; }), 0);
  EXPECT_EQ(guardedMain("p", []() -> int { throw std::bad_alloc(); }), kExitFailure);
  EXPECT_EQ(guardedMain("p", []() -> int { throw cv::Exception(-5, "m", "f", "x.cpp", 1); }),
            kExitBadInput);
}

TEST(GuardedMainDeathTest, AnExceptionLeavingAThreadExitsWithOneLine) {
  EXPECT_EXIT(guardedMain("prog",
                          [] {
                            std::thread([] { throw std::bad_alloc(); }).join();
                            return 0;
                          }),
              ::testing::ExitedWithCode(kExitFailure), "prog: stopped: out of memory");
}

TEST(OutputPaths, AnOutputOnAnInputByAnyPathIsFound) {
  test::TempDir dir;
  const fs::path in = dir.path() / "cal.yml";
  std::ofstream(in) << "x";
  fs::create_directory(dir.path() / "sub");
  fs::create_symlink(in, dir.path() / "link.yml");
  const std::vector<PathArg> inputs = {{"--calib", in}};
  for (const fs::path& out : {in, dir.path() / "sub" / ".." / "cal.yml", dir.path() / "link.yml"}) {
    const auto clash = overlappingPaths({{"--out", out}}, inputs);
    ASSERT_TRUE(clash) << out;
    EXPECT_EQ(*clash, "--out '" + out.string() + "': the same file as --calib '" + in.string() +
                          "': expected an output path that is none of the inputs");
  }
  EXPECT_FALSE(overlappingPaths({{"--out", dir.path() / "new.ply"}}, inputs));
  // Two outputs on one path, neither there yet.
  const auto twice = overlappingPaths(
      {{"--depth", dir.path() / "d.tiff"}, {"--points", dir.path() / "sub/../d.tiff"}}, inputs);
  ASSERT_TRUE(twice);
  EXPECT_NE(twice->find("expected each output its own path"), std::string::npos) << *twice;
}

}  // namespace
}  // namespace procam::cli
