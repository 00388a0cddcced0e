#pragma once
// A fresh folder for one test: under the temporary directory, named after the test, the process
// and a counter (tests of one binary may run in parallel processes), canonical so expectations
// compare with the canonical paths readers keep, and removed with everything in it at the end.
#include <cstddef>
#include <filesystem>

namespace procam::test {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // How many entries the folder holds (a writer that leaves temporaries behind shows here).
  std::size_t entries() const;

 private:
  std::filesystem::path path_;
};

}  // namespace procam::test
