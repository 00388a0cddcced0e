#include "sched/plan_builder.hpp"

#include <algorithm>
#include <cmath>

namespace procam::sched {
namespace {

std::expected<std::vector<std::uint8_t>, std::string> parseLeds(const std::string& leds) {
  std::vector<std::uint8_t> out;
  for (char c : leds) {
    switch (c) {
      case 'r':
        out.push_back(kLedRed);
        break;
      case 'g':
        out.push_back(kLedGreen);
        break;
      case 'b':
        out.push_back(kLedBlue);
        break;
      case 'w':
        out.push_back(kLedRed | kLedGreen | kLedBlue);
        break;
      default:
        return std::unexpected("display_leds '" + leds +
                               "': expected letters r, g, b or w (white: all three)");
    }
  }
  if (out.empty()) return std::unexpected("display_leds is empty: expected e.g. \"g\" or \"rgb\"");
  return out;
}

constexpr std::uint8_t kAllLeds = kLedRed | kLedGreen | kLedBlue;

// One capture plane of a code set, in projection order.
struct CapturePlane {
  SlotRole role;
  std::int16_t index;
};

std::vector<CapturePlane> codeSetPlanes(const PlanRequest& r, bool with_complements) {
  std::vector<CapturePlane> planes;
  if (r.references) {
    planes.push_back({SlotRole::White, -1});
    planes.push_back({SlotRole::Black, -1});
  }
  for (int p = 0; p < r.code_patterns; ++p) {
    planes.push_back({SlotRole::Pattern, static_cast<std::int16_t>(p)});
    if (with_complements) planes.push_back({SlotRole::Complement, static_cast<std::int16_t>(p)});
  }
  return planes;
}

Slot captureSlot(CapturePlane plane) {
  return Slot{plane.role, plane.role == SlotRole::Black ? std::uint8_t{0} : kAllLeds, plane.index};
}

class Builder {
 public:
  Builder(const PlanRequest& r, const UnitTiming& u, std::vector<std::uint8_t> leds)
      : r_(r), u_(u), leds_(std::move(leds)) {
    plan_.kind = r.kind;
    plan_.slots_per_frame = u.slots_per_frame;
    plan_.projectors = static_cast<int>(u.projectors.size());
    plan_.cameras = static_cast<int>(u.cameras.size());
    plan_.code_patterns = r.kind == PlanKind::DisplayOnly ? 0 : r.code_patterns;
    plan_.imperceptible = r.kind == PlanKind::Hidden1998 || r.kind == PlanKind::FastScan;
  }

  // A frame with every projector showing display planes (or dark, for calibration).
  FramePlan& newFrame(bool display) {
    FramePlan f;
    f.projectors.assign(static_cast<std::size_t>(plan_.projectors),
                        std::vector<Slot>(static_cast<std::size_t>(plan_.slots_per_frame)));
    if (display) {
      for (auto& proj : f.projectors) {
        std::vector<std::int16_t> next_index(8, 0);
        for (std::size_t k = 0; k < proj.size(); ++k) {
          const std::uint8_t led = leds_[k % leds_.size()];
          proj[k] = Slot{SlotRole::Display, led, next_index[led]++};
        }
      }
    }
    plan_.frames.push_back(std::move(f));
    return plan_.frames.back();
  }

  // Gives projector `p` the plane at slot k of frame f and darkens the others there.
  static void place(FramePlan& f, int p, int k, Slot slot) {
    for (std::size_t q = 0; q < f.projectors.size(); ++q)
      f.projectors[q][static_cast<std::size_t>(k)] =
          static_cast<int>(q) == p ? slot : Slot{SlotRole::Dark, 0, -1};
  }

  void trigger(FramePlan& f, int p, int k) {
    for (int c = 0; c < plan_.cameras; ++c) {
      const auto& cam = u_.cameras[static_cast<std::size_t>(c)];
      const Nanos offset = std::max(Nanos(0), u_.settle - cam.trigger_latency_min);
      f.triggers.push_back(CaptureTrigger{k, c, p, offset, cam.exposure});
    }
  }

  // Renumbers display planes so each LED's planes count 0, 1, 2... across the frame after
  // capture planes replaced some of them.
  static void renumberDisplay(FramePlan& f) {
    for (auto& proj : f.projectors) {
      std::vector<std::int16_t> next_index(8, 0);
      for (auto& s : proj)
        if (s.role == SlotRole::Display) s.index = next_index[s.leds]++;
    }
  }

  SlotPlan finish() {
    for (auto& f : plan_.frames) {
      renumberDisplay(f);
      std::sort(f.triggers.begin(), f.triggers.end(), [](const auto& a, const auto& b) {
        return a.slot != b.slot ? a.slot < b.slot : a.camera < b.camera;
      });
    }
    return std::move(plan_);
  }

  const PlanRequest& r_;
  const UnitTiming& u_;
  std::vector<std::uint8_t> leds_;
  SlotPlan plan_;
};

void buildHidden(Builder& b) {
  const int s = b.r_.pair_slot;
  const auto planes = codeSetPlanes(b.r_, /*with_complements=*/false);
  for (int p = 0; p < b.plan_.projectors; ++p) {
    for (const auto& plane : planes) {
      FramePlan& f = b.newFrame(true);
      // References travel as a white/black pair so that the frame's added light stays one flat
      // slot, as it does for a pattern with its complement. The captured plane always sits at
      // `pair_slot`, so captures stay exactly one frame apart for a 60 frames/s camera.
      if (plane.role == SlotRole::White || plane.role == SlotRole::Black) {
        const SlotRole other = plane.role == SlotRole::White ? SlotRole::Black : SlotRole::White;
        Builder::place(f, p, s, captureSlot({plane.role, -1}));
        Builder::place(f, p, s + 1, captureSlot({other, -1}));
        b.trigger(f, p, s);
      } else {
        Builder::place(f, p, s, captureSlot({SlotRole::Pattern, plane.index}));
        Builder::place(f, p, s + 1, captureSlot({SlotRole::Complement, plane.index}));
        b.trigger(f, p, s);
      }
    }
  }
}

void buildFast(Builder& b) {
  const int capture_slots = b.plan_.slots_per_frame - b.r_.fast_display_slots;
  const auto planes = codeSetPlanes(b.r_, /*with_complements=*/true);
  for (int p = 0; p < b.plan_.projectors; ++p) {
    std::size_t i = 0;
    while (i < planes.size()) {
      FramePlan& f = b.newFrame(true);
      int k = 0;
      // Pairs (white/black, pattern/complement) are never split across frames (I3).
      while (i < planes.size() && k + 2 <= capture_slots) {
        for (int j = 0; j < 2 && i < planes.size(); ++j, ++i, ++k) {
          Builder::place(f, p, k, captureSlot(planes[i]));
          b.trigger(f, p, k);
        }
      }
    }
  }
}

void buildCalibration(Builder& b) {
  const auto planes = codeSetPlanes(b.r_, /*with_complements=*/true);
  // As many captures a frame as the slowest camera's rate allows, each plane held over a group
  // of slots so it looks steady to the camera whatever its exposure within the slot.
  double min_fps = 1e9;
  for (const auto& c : b.u_.cameras) min_fps = std::min(min_fps, c.max_fps);
  const int per_frame = std::clamp(static_cast<int>(std::floor(min_fps / b.u_.frame_rate_hz)), 1,
                                   b.plan_.slots_per_frame);
  const int group = b.plan_.slots_per_frame / per_frame;
  for (int p = 0; p < b.plan_.projectors; ++p) {
    for (std::size_t i = 0; i < planes.size();) {
      FramePlan& f = b.newFrame(false);
      for (int g = 0; g < per_frame && i < planes.size(); ++g, ++i) {
        for (int k = g * group; k < (g + 1) * group; ++k)
          Builder::place(f, p, k, captureSlot(planes[i]));
        b.trigger(f, p, g * group);
      }
    }
  }
}

}  // namespace

std::expected<SlotPlan, std::string> buildPlan(const PlanRequest& r, const UnitTiming& u) {
  auto leds = parseLeds(r.display_leds);
  if (!leds) return std::unexpected(leds.error());
  if (u.slots_per_frame < 1)
    return std::unexpected("slots_per_frame " + std::to_string(u.slots_per_frame) +
                           ": expected at least 1");
  if (u.projectors.empty()) return std::unexpected("projectors: expected at least one projector");
  if (r.kind != PlanKind::DisplayOnly) {
    if (r.code_patterns < 1 || r.code_patterns > 32)
      return std::unexpected("code_patterns " + std::to_string(r.code_patterns) +
                             ": expected 1 to 32 patterns in a code set");
    if (u.cameras.empty())
      return std::unexpected(std::string("plan '") + std::string(planKindName(r.kind)) +
                             "' captures codes: expected at least one camera");
  }
  if (r.kind == PlanKind::Hidden1998 && (r.pair_slot < 0 || r.pair_slot + 1 >= u.slots_per_frame))
    return std::unexpected("pair_slot " + std::to_string(r.pair_slot) + ": expected 0 to " +
                           std::to_string(u.slots_per_frame - 2) +
                           " (the complement takes the next slot)");
  if (r.kind == PlanKind::FastScan &&
      (r.fast_display_slots < 0 || r.fast_display_slots > u.slots_per_frame - 2))
    return std::unexpected("fast_display_slots " + std::to_string(r.fast_display_slots) +
                           ": expected 0 to " + std::to_string(u.slots_per_frame - 2) +
                           " (at least one pair of capture slots)");

  Builder b(r, u, std::move(*leds));
  switch (r.kind) {
    case PlanKind::DisplayOnly:
      b.newFrame(true);
      break;
    case PlanKind::Hidden1998:
      buildHidden(b);
      break;
    case PlanKind::FastScan:
      buildFast(b);
      break;
    case PlanKind::Calibration:
      buildCalibration(b);
      break;
  }
  return b.finish();
}

std::expected<PlanRequest, std::string> parsePlanKind(const std::string& name, PlanRequest base) {
  if (name == "display")
    base.kind = PlanKind::DisplayOnly;
  else if (name == "hidden")
    base.kind = PlanKind::Hidden1998;
  else if (name == "fast")
    base.kind = PlanKind::FastScan;
  else if (name == "calibration")
    base.kind = PlanKind::Calibration;
  else
    return std::unexpected("plan kind '" + name +
                           "': expected one of display, hidden, fast, calibration");
  return base;
}

}  // namespace procam::sched
