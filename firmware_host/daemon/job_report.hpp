#pragma once
// report.md of a procamd run: sections of Markdown with their pictures, written (with every
// picture) into the output folder under temporary names and renamed into place.
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "firmware_host/daemon/output_dir.hpp"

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

// Wall time per named stage of a job, for the report's table of where the time went (the job's
// speed is one of its figures). Stages keep the order they were first timed in.
class StageTimes {
 public:
  // Times the enclosing scope into `stage`.
  class Scope {
   public:
    Scope(StageTimes& times, std::string stage)
        : times_(times), stage_(std::move(stage)), t0_(std::chrono::steady_clock::now()) {}
    ~Scope() {
      times_.add(stage_,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    StageTimes& times_;
    std::string stage_;
    std::chrono::steady_clock::time_point t0_;
  };

  void add(const std::string& stage, double seconds, std::int64_t calls = 1);
  double seconds(const std::string& stage) const;
  double total() const;
  // A Markdown table: stage, calls, seconds, share of `whole` seconds.
  std::string table(double whole) const;

 private:
  struct Entry {
    std::string stage;
    double seconds = 0;
    std::int64_t calls = 0;
  };
  std::vector<Entry> entries_;
};

}  // namespace procam::host
