#pragma once
// The run's output folder (out/ by default): every file is written under a temporary name and
// renamed into place, so a reader (or a run stopped half way) never sees a half-written file.
#include <expected>
#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "vision/atomic_file.hpp"

namespace procam::host {

class OutputDir {
 public:
  static std::expected<OutputDir, std::string> open(const std::filesystem::path& dir);
  // The exit code of a failed open() (README's rule): 2 when `dir` names a file that is not a
  // folder (the user's input), 1 when the folder could not be made (the machine's).
  static int openFailureCode(const std::filesystem::path& dir);

  const std::filesystem::path& path() const { return dir_; }
  std::expected<void, std::string> writeText(std::string_view name, std::string_view text) const;
  // PNG (8 or 16 bit) through OpenCV.
  std::expected<void, std::string> writePng(std::string_view name, const cv::Mat& image) const;
  // For writers that take a path (PLY, YAML, TIFF): `write` writes the temporary file given.
  // Whole or not at all (vision/atomic_file.hpp).
  std::expected<void, std::string> writeWith(std::string_view name,
                                             const vision::FileWriter& write) const {
    return vision::writeAtomically(dir_ / name, write);
  }

 private:
  explicit OutputDir(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path dir_;
};

}  // namespace procam::host
