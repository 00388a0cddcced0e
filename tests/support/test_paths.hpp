#pragma once
// Where tests find the repository and the shared datasets (one setting: PROCAM_SHARED, set by
// CTest from the CMake cache variable PROCAM_SHARED_DIR, default ../shared beside the checkout).
#include <filesystem>
#include <optional>

namespace procam::test {

std::filesystem::path sourceDir();
// The shared folder if it exists, else nullopt (tests then skip with code 77).
std::optional<std::filesystem::path> sharedDir();
// Marks the current test binary as skipped for want of a resource; the custom main exits 77 when
// every test that ran was skipped.
#define PROCAM_SKIP_WITHOUT(cond, why) \
  do {                                 \
    if (!(cond)) GTEST_SKIP() << why;  \
  } while (0)

}  // namespace procam::test
