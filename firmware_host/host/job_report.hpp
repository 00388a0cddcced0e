#pragma once
// report.md of a procamd run: sections of Markdown with their pictures, written (with every
// picture) into the output folder under temporary names and renamed into place.
#include <string>
#include <vector>

#include "firmware_host/host/output_dir.hpp"

namespace procam::host {

class JobReport {
 public:
  explicit JobReport(std::string title) : title_(std::move(title)) {}
  void section(const std::string& heading, const std::string& markdown);
  // Writes `image` as `file` (PNG) and puts it in the report under `caption`.
  std::expected<void, std::string> picture(const OutputDir& out, const std::string& file,
                                           const cv::Mat& image, const std::string& caption);
  // A picture written by someone else (already in the folder).
  void pictureFile(const std::string& file, const std::string& caption);
  std::string markdown() const;
  std::expected<void, std::string> write(const OutputDir& out) const;

 private:
  std::string title_;
  std::string body_;
};

}  // namespace procam::host
