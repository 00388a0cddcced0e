#include "firmware_host/cli/run_summary.hpp"

#include <fstream>

#include <opencv2/core/persistence.hpp>

namespace procam::cli {

RunSummary::RunSummary(std::string command) {
  entries_.push_back({"command", std::move(command)});
}

RunSummary& RunSummary::add(std::string key, double value) {
  entries_.push_back({std::move(key), value});
  return *this;
}

RunSummary& RunSummary::add(std::string key, int value) {
  entries_.push_back({std::move(key), value});
  return *this;
}

RunSummary& RunSummary::add(std::string key, std::string value) {
  entries_.push_back({std::move(key), std::move(value)});
  return *this;
}

RunSummary& RunSummary::addDecoding(const CodeArgs& given, const CodeOptions& code,
                                    const vision::DecodeOptions& options) {
  const vision::CodeSpec& spec = code.spec;
  const vision::CodeParams& p = spec.params();
  add("layout", given.layout).add("frames", static_cast<int>(code.frames.size()));
  add("codes", std::string(vision::familyName(spec.family())));
  add("proj_width", p.proj_width).add("proj_height", p.proj_height).add("step", p.step);
  add("bits_cols", spec.axis(vision::Axis::kCols).bits);
  add("bits_rows", spec.axis(vision::Axis::kRows).bits);
  add("centred", p.centred ? 1 : 0);
  add("decision", std::string(decisionName(options.decision)));
  add("black_threshold", options.shadow_threshold).add("white_threshold", options.min_margin);
  add("relative_margin", options.min_relative_margin);
  add("subpixel", options.subpixel ? 1 : 0);
  return *this;
}

std::string RunSummary::yaml() const {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  for (const Entry& e : entries_) std::visit([&](const auto& v) { fs << e.key << v; }, e.value);
  return fs.releaseAndGetString();
}

std::expected<void, std::string> RunSummary::stage(vision::OutputSet& outputs,
                                                   const std::filesystem::path& target) const {
  const std::string text = yaml();
  std::ofstream out(outputs.stage(target), std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out)
    return std::unexpected(target.string() +
                           ": cannot write, expected a writable folder with room");
  return {};
}

std::filesystem::path summaryBeside(const std::filesystem::path& output,
                                    const std::string& command) {
  std::filesystem::path p = output;
  p.replace_extension("." + command + ".yml");
  return p;
}

}  // namespace procam::cli
