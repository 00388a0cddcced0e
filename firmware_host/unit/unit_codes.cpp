#include "firmware_host/unit/unit_codes.hpp"

namespace procam::unit {

std::expected<UnitCodeSet, std::string> makeUnitCodeSet(int code_patterns, bool references,
                                                        cv::Size projector) {
  auto both =
      vision::CodeSpec::make({.proj_width = projector.width, .proj_height = projector.height});
  if (!both) return std::unexpected(both.error());
  const int col_bits = both->axis(vision::Axis::kCols).bits;
  const int row_bits = both->axis(vision::Axis::kRows).bits;
  const bool rows = code_patterns == col_bits + row_bits;
  if (code_patterns != col_bits && !rows)
    return std::unexpected("plan code_patterns " + std::to_string(code_patterns) + ": expected " +
                           std::to_string(col_bits) + " (the column bits of a " +
                           std::to_string(projector.width) + "x" +
                           std::to_string(projector.height) + " projector) or " +
                           std::to_string(col_bits + row_bits) + " (columns and rows)");
  auto spec = vision::CodeSpec::make(
      {.proj_width = projector.width, .proj_height = projector.height, .rows = rows});
  if (!spec) return std::unexpected(spec.error());
  UnitCodeSet set{*spec, {}, {}, {}, {}};
  if (references) {
    set.frames.push_back({vision::FrameRole::kWhite, vision::Axis::kCols, 0});
    set.frames.push_back({vision::FrameRole::kBlack, vision::Axis::kCols, 0});
    set.white = cv::Mat(projector, CV_8UC1, cv::Scalar(255));
    set.black = cv::Mat::zeros(projector, CV_8UC1);
  }
  for (int p = 0; p < code_patterns; ++p) {
    const bool col = p < col_bits;
    const vision::Axis axis = col ? vision::Axis::kCols : vision::Axis::kRows;
    const int bit = col ? col_bits - 1 - p : row_bits - 1 - (p - col_bits);
    set.frames.push_back({vision::FrameRole::kPattern, axis, bit});
    set.patterns.push_back(set.spec.renderPlane(axis, bit, false));
  }
  return set;
}

std::optional<vision::FrameTag> UnitCodeSet::tagOf(sched::SlotRole role, int pattern) const {
  const std::size_t refs = white.empty() ? 0 : 2;
  switch (role) {
    case sched::SlotRole::White:
      if (refs) return frames[0];
      return std::nullopt;
    case sched::SlotRole::Black:
      if (refs) return frames[1];
      return std::nullopt;
    case sched::SlotRole::Pattern:
      if (pattern >= 0 && static_cast<std::size_t>(pattern) < patterns.size())
        return frames[refs + static_cast<std::size_t>(pattern)];
      return std::nullopt;
    case sched::SlotRole::Complement:
      if (pattern >= 0 && static_cast<std::size_t>(pattern) < patterns.size()) {
        vision::FrameTag t = frames[refs + static_cast<std::size_t>(pattern)];
        t.role = vision::FrameRole::kComplement;
        return t;
      }
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

cv::Mat UnitCodeSet::planeOf(sched::SlotRole role, int pattern) const {
  const cv::Size size = spec.projectorSize();
  switch (role) {
    case sched::SlotRole::White:
      return white.empty() ? cv::Mat(size, CV_8UC1, cv::Scalar(255)) : white;
    case sched::SlotRole::Black:
      return black.empty() ? cv::Mat::zeros(size, CV_8UC1) : black;
    case sched::SlotRole::Pattern:
    case sched::SlotRole::Complement:
      if (pattern < 0 || static_cast<std::size_t>(pattern) >= patterns.size()) return {};
      if (role == sched::SlotRole::Pattern) return patterns[static_cast<std::size_t>(pattern)];
      return 255 - patterns[static_cast<std::size_t>(pattern)];
    default:
      return {};
  }
}

}  // namespace procam::unit
