#include "firmware_host/host/job_report.hpp"

namespace procam::host {

void JobReport::section(const std::string& heading, const std::string& markdown) {
  body_ += "\n## " + heading + "\n\n" + markdown;
  if (!markdown.empty() && markdown.back() != '\n') body_ += '\n';
}

std::expected<void, std::string> JobReport::picture(const OutputDir& out, const std::string& file,
                                                    const cv::Mat& image,
                                                    const std::string& caption) {
  if (auto r = out.writePng(file, image); !r) return r;
  pictureFile(file, caption);
  return {};
}

void JobReport::pictureFile(const std::string& file, const std::string& caption) {
  body_ += "\n![" + caption + "](" + file + ")\n\n*" + caption + "*\n";
}

std::string JobReport::markdown() const {
  return "# " + title_ + "\n" + body_;
}

std::expected<void, std::string> JobReport::write(const OutputDir& out) const {
  return out.writeText("report.md", markdown());
}

}  // namespace procam::host
