#include "firmware_host/daemon/output_dir.hpp"

#include <fstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "firmware_host/cli/args.hpp"
#include "vision/opencv_error.hpp"

namespace procam::host {

std::expected<OutputDir, std::string> OutputDir::open(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    return std::unexpected(dir.string() + ": cannot create the output folder: " +
                           (ec ? ec.message() : std::string("not a folder")));
  return OutputDir(dir);
}

int OutputDir::openFailureCode(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)
             ? cli::kExitBadInput
             : cli::kExitFailure;
}

std::expected<void, std::string> OutputDir::writeText(std::string_view name,
                                                      std::string_view text) const {
  return writeWith(name, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
    std::ofstream out(tmp, std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) return std::unexpected((dir_ / name).string() + ": cannot write");
    return {};
  });
}

std::expected<void, std::string> OutputDir::writePng(std::string_view name,
                                                     const cv::Mat& image) const {
  return writeWith(name, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
    try {
      if (image.empty() || !cv::imwrite(tmp.string(), image))
        return std::unexpected((dir_ / name).string() + ": cannot write the PNG");
    } catch (const cv::Exception& e) {
      return std::unexpected((dir_ / name).string() + ": " + vision::openCvRefusal(e));
    }
    return {};
  });
}

}  // namespace procam::host
