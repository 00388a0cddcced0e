#include "tests/support/test_paths.hpp"

#include <cstdlib>

namespace procam::test {

std::filesystem::path sourceDir() {
  if (const char* s = std::getenv("PROCAM_SOURCE_DIR")) return s;
  return std::filesystem::current_path();
}

std::optional<std::filesystem::path> sharedDir() {
  std::filesystem::path p;
  if (const char* s = std::getenv("PROCAM_SHARED")) {
    p = s;
  } else {
    p = sourceDir() / ".." / "shared";
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(p / "datasets", ec)) return std::nullopt;
  return p;
}

}  // namespace procam::test
