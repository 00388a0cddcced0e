#include "firmware_host/cli/guarded_main.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ios>
#include <new>
#include <stdexcept>
#include <system_error>

#include <opencv2/core.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "vision/opencv_error.hpp"

namespace procam::cli {
namespace {

// The name std::terminate's handler prints; set once, before anything can throw.
std::string& programName() {
  static std::string name = "procam";
  return name;
}

[[noreturn]] void onTerminate() {
  const Escaped e = describeEscaped(std::current_exception());
  printError(programName(), e.message);
  std::fflush(stderr);
  std::_Exit(e.exit_code);
}

}  // namespace

Escaped describeEscaped(std::exception_ptr error) {
  const std::string memory =
      "stopped: out of memory: expected inputs within docs/limits.md's "
      "bounds and the memory they need free";
  if (!error)
    return {kExitFailure, "stopped: std::terminate without an exception: expected none (a bug)"};
  try {
    std::rethrow_exception(error);
  } catch (const cv::Exception& e) {
    // OpenCV's own words stay out of the message: where it gave up says enough.
    if (e.code == cv::Error::StsNoMem) return {kExitFailure, memory};
    return {kExitBadInput, "stopped: " + vision::openCvRefusal(e) +
                               ": expected inputs within docs/limits.md's bounds"};
  } catch (const std::bad_alloc&) {
    return {kExitFailure, memory};
  } catch (const std::filesystem::filesystem_error& e) {
    return {kExitFailure, "stopped: file system: " +
                              (e.path1().empty() ? std::string() : e.path1().string() + ": ") +
                              e.code().message() +
                              ": expected readable inputs and a writable "
                              "output folder"};
  } catch (const std::system_error& e) {  // std::ios_base::failure too
    return {kExitFailure, "stopped: " + e.code().message() +
                              ": expected the files and devices the command names to work"};
  } catch (const std::logic_error& e) {
    return {kExitBadInput, "stopped: an input procam did not check (" + std::string(e.what()) +
                               "): expected inputs within docs/limits.md's bounds"};
  } catch (const std::exception& e) {
    return {kExitFailure, "stopped: " + std::string(e.what()) + ": expected no such failure"};
  } catch (...) {
    return {kExitFailure, "stopped: an unknown exception: expected none (a bug)"};
  }
}

int guardedMain(const std::string& program, const std::function<int()>& body) {
  programName() = program;
  std::set_terminate(&onTerminate);
  try {
    return body();
  } catch (...) {
    const Escaped e = describeEscaped(std::current_exception());
    printError(program, e.message);
    return e.exit_code;
  }
}

}  // namespace procam::cli
