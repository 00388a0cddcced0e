#include "vision/device_pose.hpp"

#include <cmath>
#include <unordered_map>

#include <opencv2/calib3d.hpp>

#include "vision/calib_format.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {

std::expected<Pose, std::string> rigidTransformFromPoints(const std::vector<cv::Vec3d>& a,
                                                          const std::vector<cv::Vec3d>& b) {
  if (a.size() != b.size() || a.size() < 3)
    return std::unexpected(
        detail::format("rigid transform: {} and {} points, expected the same number, at least 3",
                       a.size(), b.size()));
  cv::Vec3d ca(0, 0, 0), cb(0, 0, 0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca *= 1.0 / double(a.size());
  cb *= 1.0 / double(b.size());
  cv::Matx33d H = cv::Matx33d::zeros();
  for (std::size_t i = 0; i < a.size(); ++i) H += (b[i] - cb) * (a[i] - ca).t();
  cv::Mat w, u, vt;
  cv::SVD::compute(cv::Mat(H), w, u, vt);
  if (w.at<double>(1) < 1e-9 * std::max(1.0, w.at<double>(0)))
    return std::unexpected("rigid transform: the points lie on one line (or one point)");
  cv::Mat D = cv::Mat::eye(3, 3, CV_64F);
  if (cv::determinant(u * vt) < 0) D.at<double>(2, 2) = -1;
  const cv::Mat R = u * D * vt;
  Pose p;
  p.R = cv::Matx33d(R.ptr<double>());
  p.T = cb - p.R * ca;
  return p;
}

std::expected<Pose, std::string> relateThroughBoard(const BoardSpec& board,
                                                    const std::vector<Pose>& board_to_a,
                                                    const std::vector<Pose>& board_to_b) {
  if (board_to_a.size() != board_to_b.size() || board_to_a.empty())
    return std::unexpected(detail::format(
        "relate through board: {} poses in A and {} in B, expected the same number, at least 1",
        board_to_a.size(), board_to_b.size()));
  std::vector<cv::Vec3d> pa, pb;
  for (std::size_t k = 0; k < board_to_a.size(); ++k)
    for (const auto& o : board.objectPoints()) {
      const cv::Vec3d X(o.x, o.y, o.z);
      pa.push_back(board_to_a[k].apply(X));
      pb.push_back(board_to_b[k].apply(X));
    }
  return rigidTransformFromPoints(pa, pb);
}

PairRelation relatePairs(const ProCamRig& a, const ProCamRig& b, const Pose& camA_to_camB) {
  PairRelation r;
  r.camA_to_camB = camA_to_camB;
  r.camA_to_projB = camA_to_camB.then(b.cam_to_proj);
  r.projA_to_camB = a.cam_to_proj.inverse().then(camA_to_camB);
  r.projA_to_projB = r.projA_to_camB.then(b.cam_to_proj);
  return r;
}

std::expected<std::vector<CodeCorrespondence>, std::string> matchByCodes(
    const cv::Mat& col_a, const cv::Mat& row_a, const cv::Mat& points_a, const cv::Mat& col_b,
    const cv::Mat& row_b, double cell_px) {
  if (col_a.type() != CV_32F || row_a.type() != CV_32F || col_a.size() != row_a.size() ||
      points_a.type() != CV_32FC3 || points_a.size() != col_a.size())
    return std::unexpected(
        "match by codes: camera A needs CV_32F col/row and a CV_32FC3 point map "
        "of one size");
  if (col_b.type() != CV_32F || row_b.type() != CV_32F || col_b.size() != row_b.size())
    return std::unexpected("match by codes: camera B needs CV_32F col/row maps of one size");
  if (!(cell_px > 0)) return std::unexpected("match by codes: cell size must be positive");
  struct Acc {
    cv::Vec3d sa{0, 0, 0};
    cv::Point2d sb{0, 0};
    int na = 0, nb = 0;
  };
  std::unordered_map<std::int64_t, Acc> cells;
  auto key = [&](float c, float r) {
    const auto ci = static_cast<std::int64_t>(std::floor(c / cell_px));
    const auto ri = static_cast<std::int64_t>(std::floor(r / cell_px));
    return (ri << 32) ^ (ci & 0xffffffff);
  };
  for (int y = 0; y < col_a.rows; ++y)
    for (int x = 0; x < col_a.cols; ++x) {
      const float c = col_a.at<float>(y, x), r = row_a.at<float>(y, x);
      const cv::Vec3f p = points_a.at<cv::Vec3f>(y, x);
      if (!std::isfinite(c) || !std::isfinite(r) || !std::isfinite(p[2])) continue;
      Acc& acc = cells[key(c, r)];
      acc.sa += cv::Vec3d(p[0], p[1], p[2]);
      ++acc.na;
    }
  for (int y = 0; y < col_b.rows; ++y)
    for (int x = 0; x < col_b.cols; ++x) {
      const float c = col_b.at<float>(y, x), r = row_b.at<float>(y, x);
      if (!std::isfinite(c) || !std::isfinite(r)) continue;
      auto it = cells.find(key(c, r));
      if (it == cells.end()) continue;
      it->second.sb += cv::Point2d(x, y);
      ++it->second.nb;
    }
  std::vector<CodeCorrespondence> out;
  for (const auto& [k, acc] : cells) {
    if (acc.na == 0 || acc.nb == 0) continue;
    CodeCorrespondence m;
    m.point_a = acc.sa * (1.0 / acc.na);
    m.pixel_b = acc.sb * (1.0 / acc.nb);
    m.count_a = acc.na;
    m.count_b = acc.nb;
    out.push_back(m);
  }
  return out;
}

std::expected<Pose, std::string> cameraPoseFromCodes(const std::vector<CodeCorrespondence>& m,
                                                     const CameraModel& cam) {
  if (m.size() < 6)
    return std::unexpected(detail::format(
        "camera pose from codes: {} shared code cells, at least 6 needed (do the cameras see the "
        "same lit surface?)",
        m.size()));
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const auto& c : m) {
    obj.emplace_back(c.point_a[0], c.point_a[1], c.point_a[2]);
    img.push_back(c.pixel_b);
  }
  cv::Mat rvec, tvec, inliers;
  try {
    const cv::Mat K(cam.K);
    if (!cv::solvePnPRansac(obj, img, K, cam.distortionMat(), rvec, tvec, false, 500, 2.0f, 0.999,
                            inliers, cv::SOLVEPNP_EPNP) ||
        inliers.rows < 6)
      return std::unexpected("camera pose from codes: no consistent pose (RANSAC failed)");
    std::vector<cv::Point3d> o2;
    std::vector<cv::Point2d> i2;
    for (int k = 0; k < inliers.rows; ++k) {
      o2.push_back(obj[static_cast<std::size_t>(inliers.at<int>(k))]);
      i2.push_back(img[static_cast<std::size_t>(inliers.at<int>(k))]);
    }
    cv::solvePnPRefineLM(o2, i2, K, cam.distortionMat(), rvec, tvec);
  } catch (const cv::Exception& e) {
    return std::unexpected(std::string("camera pose from codes: ") + openCvRefusal(e));
  }
  return Pose::fromRodrigues(cv::Vec3d(rvec.ptr<double>()), cv::Vec3d(tvec.ptr<double>()));
}

}  // namespace procam::vision
