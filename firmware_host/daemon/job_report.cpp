#include "firmware_host/daemon/job_report.hpp"

#include <cstdio>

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

void StageTimes::add(const std::string& stage, double seconds, std::int64_t calls) {
  for (auto& e : entries_)
    if (e.stage == stage) {
      e.seconds += seconds;
      e.calls += calls;
      return;
    }
  entries_.push_back({stage, seconds, calls});
}

double StageTimes::seconds(const std::string& stage) const {
  for (const auto& e : entries_)
    if (e.stage == stage) return e.seconds;
  return 0;
}

double StageTimes::total() const {
  double t = 0;
  for (const auto& e : entries_) t += e.seconds;
  return t;
}

std::string StageTimes::table(double whole) const {
  std::string md = "| stage | calls | wall s | share |\n|---|---|---|---|\n";
  for (const auto& e : entries_) {
    char row[256];
    std::snprintf(row, sizeof row, "| %s | %lld | %.2f | %.0f %% |\n", e.stage.c_str(),
                  static_cast<long long>(e.calls), e.seconds,
                  whole > 0 ? 100.0 * e.seconds / whole : 0.0);
    md += row;
  }
  return md;
}

}  // namespace procam::host
