#include "firmware_host/sim_unit/sim_calibration_board.hpp"
#include "vision/opencv_error.hpp"

#include <cmath>

#include <opencv2/imgcodecs.hpp>

namespace procam::unit {
namespace {

// The scene decodes textures from sRGB (IEC 61966-2-1): encode the linear reflectance so the
// printed black has exactly the reflectance asked for.
double linearToSrgb(double v) {
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

}  // namespace

vision::Pose parkedBoardPose(const hw::sim::Installation& inst) {
  vision::Pose p;
  p.T = {inst.room.size_mm[0] / 2, -2000.0, 1000.0};
  return p;
}

std::expected<void, std::string> addSimChessboard(hw::sim::Installation& inst,
                                                  const SimChessboard& b,
                                                  const std::filesystem::path& texture_dir) {
  if (b.board.kind != vision::BoardKind::kChess || b.board.inner.width < 2 ||
      b.board.inner.height < 2 || !(b.board.spacing_mm > 0))
    return std::unexpected("simulated board '" + b.board.describe() +
                           "': expected a chessboard with at least 2x2 inner corners");
  if (b.texels_per_square < 2 || !(b.black >= 0 && b.black <= 1) || !(b.border_squares >= 0))
    return std::unexpected("simulated board '" + b.object +
                           "': expected texels_per_square >= 2, black in 0..1, border >= 0");
  for (const auto& o : inst.objects)
    if (o.name == b.object)
      return std::unexpected("installation '" + inst.name + "': object '" + b.object +
                             "' already exists: expected a free name for the calibration board");

  // Squares: (inner + 1) per axis; square (i, j) spans board x in [(i-1)s, is], y likewise.
  // Square (i, j) is black when i + j is even, so the first inner cell (square (1, 1)) is black:
  // the unit's detection order relies on that to tell the board from its 180-degree turn.
  const int sq_x = b.board.inner.width + 1, sq_y = b.board.inner.height + 1;
  const int t = b.texels_per_square;
  const int border = static_cast<int>(std::lround(b.border_squares * t));
  const int w = sq_x * t + 2 * border, h = sq_y * t + 2 * border;
  const auto white = static_cast<unsigned char>(255);
  const auto dark = static_cast<unsigned char>(std::lround(255 * linearToSrgb(b.black)));
  cv::Mat tex(h, w, CV_8UC1, cv::Scalar(white));
  for (int j = 0; j < sq_y; ++j)
    for (int i = 0; i < sq_x; ++i)
      if ((i + j) % 2 == 0)
        tex(cv::Rect(border + i * t, border + j * t, t, t)).setTo(cv::Scalar(dark));

  std::error_code ec;
  std::filesystem::create_directories(texture_dir, ec);
  const std::filesystem::path png = texture_dir / (b.object + ".png");
  bool written = false;
  try {
    written = cv::imwrite(png.string(), tex);
  } catch (const cv::Exception& e) {
    return std::unexpected(png.string() + ": " + vision::openCvRefusal(e));
  }
  if (!written) return std::unexpected(png.string() + ": could not write the board's texture");

  const double s = b.board.spacing_mm;
  const double margin = s * (1.0 + static_cast<double>(border) / t);  // first corner to print edge
  hw::sim::PartSpec print;
  print.name = "print";
  print.shape.kind = hw::sim::ShapeKind::Quad;
  print.shape.a = {-margin, -margin, 0};
  print.shape.b = {static_cast<double>(w) / t * s, 0, 0};  // top edge: along the columns
  print.shape.c = {0, static_cast<double>(h) / t * s, 0};  // left edge: along the rows
  print.material.albedo = b.albedo;
  print.material.texture = std::filesystem::absolute(png).string();

  hw::sim::ObjectSpec o;
  o.name = b.object;
  o.movable = true;
  o.position_mm = parkedBoardPose(inst).T;
  o.parts.push_back(std::move(print));
  inst.objects.push_back(std::move(o));
  return {};
}

}  // namespace procam::unit
