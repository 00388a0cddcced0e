#include "vision/triangulation_io.hpp"

#include <cmath>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "vision/atomic_file.hpp"
#include "vision/calib_format.hpp"
#include "vision/finite_point.hpp"
#include "vision/opencv_error.hpp"
#include "vision/ply_io.hpp"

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
          return Err(path.string() + ": cannot write TIFF: " + openCvRefusal(e));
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
      if (isFinitePoint(p)) ++count;
    }
  std::vector<std::string> properties = {"float x", "float y", "float z"};
  if (extras.colour)
    properties.insert(properties.end(), {"uchar red", "uchar green", "uchar blue"});
  if (extras.reflectance) properties.push_back("float reflectance");
  if (extras.ray_gap) properties.push_back("float ray_gap");
  std::string out = plyHeader("procam scan, camera frame, mm", count, properties);
  out.reserve(out.size() + count * (12 + (extras.colour ? 3 : 0) + (extras.reflectance ? 4 : 0) +
                                    (extras.ray_gap ? 4 : 0)));
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x) {
      const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
      if (!isFinitePoint(p)) continue;
      for (int k = 0; k < 3; ++k) plyAppend(out, p[k]);
      if (extras.colour) {
        if (extras.colour->type() == CV_8UC3) {
          const cv::Vec3b c = extras.colour->at<cv::Vec3b>(y, x);  // BGR: PLY wants red first
          for (int k = 2; k >= 0; --k) plyAppend(out, c[k]);
        } else {
          for (int k = 0; k < 3; ++k) plyAppend(out, extras.colour->at<unsigned char>(y, x));
        }
      }
      if (extras.reflectance) plyAppend(out, extras.reflectance->at<float>(y, x));
      if (extras.ray_gap) plyAppend(out, extras.ray_gap->at<float>(y, x));
    }
  auto written = writeBytesAtomically(path, out);
  if (!written) return Err(written.error());
  return count;
}

}  // namespace procam::vision
