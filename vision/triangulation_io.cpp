#include "vision/triangulation_io.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "vision/atomic_file.hpp"
#include "vision/calib_format.hpp"

namespace procam::vision {

namespace {

using Err = std::unexpected<std::string>;

std::expected<void, std::string> writeTiff(const std::filesystem::path& path, const cv::Mat& m) {
  return writeAtomically(
      path, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
        try {
          // An explicit compression: without it OpenCV stores 3-channel float as lossy LogLuv.
          const std::vector<int> params = {cv::IMWRITE_TIFF_COMPRESSION, 5 /* LZW, lossless */};
          if (!cv::imwrite(tmp.string(), m, params))
            return Err(path.string() + ": TIFF encoder refused to write");
        } catch (const cv::Exception& e) {
          return Err(path.string() + ": cannot write TIFF: " + e.what());
        }
        return {};
      });
}

}  // namespace

std::expected<void, std::string> writePointMapTiff(const std::filesystem::path& path,
                                                   const cv::Mat& points) {
  if (points.type() != CV_32FC3) return Err(path.string() + ": point map must be CV_32FC3");
  return writeTiff(path, points);
}

std::expected<void, std::string> writeDepthTiff(const std::filesystem::path& path,
                                                const cv::Mat& points) {
  if (points.type() != CV_32FC3) return Err(path.string() + ": point map must be CV_32FC3");
  cv::Mat z;
  cv::extractChannel(points, z, 2);
  return writeTiff(path, z);
}

std::expected<std::size_t, std::string> writePly(const std::filesystem::path& path,
                                                 const cv::Mat& points, const PlyExtras& extras) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
  if (points.type() != CV_32FC3) return Err(path.string() + ": point map must be CV_32FC3");
  auto sameSize = [&](const cv::Mat* m, int type1, int type2,
                      const char* what) -> std::expected<void, std::string> {
    if (!m) return {};
    if (m->size() != points.size() || (m->type() != type1 && m->type() != type2))
      return Err(detail::format("{}: {} image is {}x{} type {}, expected {}x{} like the points",
                                path.string(), what, m->cols, m->rows, m->type(), points.cols,
                                points.rows));
    return {};
  };
  if (auto r = sameSize(extras.colour, CV_8UC3, CV_8UC1, "colour"); !r) return Err(r.error());
  if (auto r = sameSize(extras.reflectance, CV_32F, CV_32F, "reflectance"); !r)
    return Err(r.error());
  if (auto r = sameSize(extras.ray_gap, CV_32F, CV_32F, "ray gap"); !r) return Err(r.error());

  std::size_t count = 0;
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x) {
      const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) ++count;
    }
  std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment procam scan, camera frame, mm\n";
  header += "element vertex " + std::to_string(count) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (extras.colour) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (extras.reflectance) header += "property float reflectance\n";
  if (extras.ray_gap) header += "property float ray_gap\n";
  header += "end_header\n";

  auto written = writeAtomically(
      path, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) return Err(tmp.string() + ": cannot open for writing");
        out.write(header.data(), static_cast<std::streamsize>(header.size()));
        std::vector<char> rec;
        for (int y = 0; y < points.rows; ++y)
          for (int x = 0; x < points.cols; ++x) {
            const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
            if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
            rec.clear();
            auto put = [&](const void* d, std::size_t n) {
              rec.insert(rec.end(), static_cast<const char*>(d), static_cast<const char*>(d) + n);
            };
            put(&p, sizeof p);
            if (extras.colour) {
              unsigned char rgb[3];
              if (extras.colour->type() == CV_8UC3) {
                const cv::Vec3b c = extras.colour->at<cv::Vec3b>(y, x);
                rgb[0] = c[2];
                rgb[1] = c[1];
                rgb[2] = c[0];
              } else {
                rgb[0] = rgb[1] = rgb[2] = extras.colour->at<unsigned char>(y, x);
              }
              put(rgb, 3);
            }
            if (extras.reflectance) put(&extras.reflectance->at<float>(y, x), sizeof(float));
            if (extras.ray_gap) put(&extras.ray_gap->at<float>(y, x), sizeof(float));
            out.write(rec.data(), static_cast<std::streamsize>(rec.size()));
          }
        out.close();
        if (!out) return Err(path.string() + ": write failed (disk full?)");
        return {};
      });
  if (!written) return Err(written.error());
  return count;
}

}  // namespace procam::vision
