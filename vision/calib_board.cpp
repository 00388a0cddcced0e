#include "vision/calib_board.hpp"

#include <charconv>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/calib_format.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {

std::vector<cv::Point3f> BoardSpec::objectPoints() const {
  std::vector<cv::Point3f> p;
  const float s = static_cast<float>(spacing_mm);
  for (int y = 0; y < inner.height; ++y)
    for (int x = 0; x < inner.width; ++x) {
      if (kind == BoardKind::kAsymmetricCircles)
        p.emplace_back(float(2 * x + y % 2) * s, float(y) * s, 0.f);
      else
        p.emplace_back(float(x) * s, float(y) * s, 0.f);
    }
  return p;
}

std::vector<cv::Point2f> BoardSpec::outline(double m) const {
  const float s = static_cast<float>(spacing_mm), mm = static_cast<float>(m) * s;
  const float w = (kind == BoardKind::kAsymmetricCircles ? float(2 * inner.width - 1)
                                                         : float(inner.width - 1)) *
                  s;
  const float h = float(inner.height - 1) * s;
  return {{-mm, -mm}, {w + mm, -mm}, {w + mm, h + mm}, {-mm, h + mm}};
}

std::string BoardSpec::describe() const {
  const char* k = kind == BoardKind::kChess     ? "chess"
                  : kind == BoardKind::kCircles ? "circles"
                                                : "acircles";
  return detail::format("{}:{}x{}:{}", k, inner.width, inner.height, spacing_mm);
}

std::expected<BoardSpec, std::string> parseBoardSpec(const std::string& text) {
  auto bad = [&](const std::string& why) {
    return std::unexpected("board '" + text + "': " + why +
                           " (expected chess|circles|acircles:COLSxROWS:MM, e.g. chess:9x7:75)");
  };
  const auto c1 = text.find(':');
  const auto c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
  if (c2 == std::string::npos) return bad("needs three ':'-separated parts");
  BoardSpec b;
  const std::string kind = text.substr(0, c1);
  if (kind == "chess")
    b.kind = BoardKind::kChess;
  else if (kind == "circles")
    b.kind = BoardKind::kCircles;
  else if (kind == "acircles")
    b.kind = BoardKind::kAsymmetricCircles;
  else
    return bad("unknown kind '" + kind + "'");
  const std::string dims = text.substr(c1 + 1, c2 - c1 - 1);
  const auto x = dims.find('x');
  if (x == std::string::npos) return bad("size '" + dims + "' is not COLSxROWS");
  auto toInt = [](const std::string& s, int& v) {
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
  };
  if (!toInt(dims.substr(0, x), b.inner.width) || !toInt(dims.substr(x + 1), b.inner.height))
    return bad("size '" + dims + "' is not two whole numbers");
  if (b.inner.width < 2 || b.inner.height < 2 || b.inner.width > 100 || b.inner.height > 100)
    return bad("size must be 2..100 in each direction");
  const std::string mm = text.substr(c2 + 1);
  char* end = nullptr;
  b.spacing_mm = std::strtod(mm.c_str(), &end);
  if (mm.empty() || end != mm.c_str() + mm.size() || !(b.spacing_mm > 0) || !(b.spacing_mm < 1e5))
    return bad("spacing '" + mm + "' is not a positive number of millimetres");
  return b;
}

BoardDetection detectBoard(const BoardSpec& board, const cv::Mat& grey, const std::string& view) {
  BoardDetection d;
  d.view = view;
  if (grey.empty() || grey.type() != CV_8UC1) {
    d.failure = "image is empty or not 8-bit grey";
    return d;
  }
  try {
    std::vector<cv::Point2f> c;
    bool ok = false;
    if (board.kind == BoardKind::kChess) {
      // The sector detector is sub-pixel accurate by itself; the exhaustive search and the
      // upsampled accuracy mode are several times slower: only when the quick one fails.
      ok = cv::findChessboardCornersSB(grey, board.inner, c, 0);
      if (!ok)
        ok = cv::findChessboardCornersSB(grey, board.inner, c,
                                         cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
      if (!ok) {
        ok = cv::findChessboardCorners(grey, board.inner, c,
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
        if (ok)
          cv::cornerSubPix(grey, c, {5, 5}, {-1, -1},
                           {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3});
      }
    } else {
      const int flags = board.kind == BoardKind::kCircles ? cv::CALIB_CB_SYMMETRIC_GRID
                                                          : cv::CALIB_CB_ASYMMETRIC_GRID;
      ok = cv::findCirclesGrid(grey, board.inner, c, flags);
    }
    if (!ok || c.size() != static_cast<std::size_t>(board.inner.area())) {
      d.failure = detail::format("no complete {} board found ({} points expected)",
                                 board.describe(), board.inner.area());
      return d;
    }
    d.corners = std::move(c);
  } catch (const cv::Exception& e) {
    d.failure = "board detection: " + openCvRefusal(e);
  }
  return d;
}

}  // namespace procam::vision
