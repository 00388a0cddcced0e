#pragma once
// Every number a command used and measured (thresholds, bits, step, coverage, times), as OpenCV
// FileStorage YAML beside its outputs, so a run on a real rig can be repeated and compared by tools
// (cv::FileStorage, yaml-cpp) rather than by reading the terminal. Written through the command's
// vision::OutputSet, so the summary and the outputs it describes appear together or not at all.
#include <expected>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "firmware_host/cli/code_options.hpp"
#include "vision/decoder.hpp"
#include "vision/output_set.hpp"

namespace procam::cli {

class RunSummary {
 public:
  explicit RunSummary(std::string command);
  // Keys are FileStorage names: letters, digits and '_' (a key twice keeps both; avoid it).
  RunSummary& add(std::string key, double value);
  RunSummary& add(std::string key, int value);
  RunSummary& add(std::string key, std::string value);
  // The code and decoding options as used (after the sequence file and the defaults).
  RunSummary& addDecoding(const CodeArgs& given, const CodeOptions& code,
                          const vision::DecodeOptions& options);

  std::string yaml() const;
  // Written to `outputs`' staging name for `target`; in place when the set commits.
  std::expected<void, std::string> stage(vision::OutputSet& outputs,
                                         const std::filesystem::path& target) const;

 private:
  struct Entry {
    std::string key;
    std::variant<double, int, std::string> value;
  };
  std::vector<Entry> entries_;
};

// "cloud.ply" -> "cloud.scan.yml": the summary's name beside a single-file output.
std::filesystem::path summaryBeside(const std::filesystem::path& output,
                                    const std::string& command);

}  // namespace procam::cli
