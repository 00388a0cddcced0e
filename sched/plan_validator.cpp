#include "sched/plan_validator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "sched/frame_grid.hpp"

namespace procam::sched {
namespace {

std::string us(Nanos d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f us", toMicros(d));
  return buf;
}

class Checker {
 public:
  Checker(const SlotPlan& plan, const UnitTiming& unit)
      : plan_(plan),
        unit_(unit),
        grid_(TimePoint{}, framePeriodForRate(unit.frame_rate_hz),
              std::max(plan.slots_per_frame, 1)) {}

  std::vector<Violation> run() {
    checkShape();
    if (!shape_ok_) return std::move(out_);
    checkCoverage();
    if (plan_.imperceptible) checkImperceptibility();
    checkExposures();
    checkProjectors();
    checkCameras();
    checkBudgets();
    return std::move(out_);
  }

 private:
  void add(std::string rule, std::int64_t frame, int slot, int projector, int camera,
           std::string message) {
    out_.push_back(Violation{std::move(rule), frame, slot, projector, camera, std::move(message)});
  }

  // I1/I2 preconditions: a grid can be laid and every frame has one role per slot per projector.
  void checkShape() {
    const Nanos period = framePeriodForRate(unit_.frame_rate_hz);
    if (!(unit_.frame_rate_hz > 0) || plan_.slots_per_frame < 1 ||
        period.count() < plan_.slots_per_frame) {
      add("I1", -1, -1, -1, -1,
          "frame rate " + std::to_string(unit_.frame_rate_hz) + " Hz with " +
              std::to_string(plan_.slots_per_frame) +
              " slots: expected a positive rate and at least 1 ns a slot");
      shape_ok_ = false;
    }
    if (plan_.slots_per_frame != unit_.slots_per_frame) {
      add("I2", -1, -1, -1, -1,
          "plan has " + std::to_string(plan_.slots_per_frame) + " slots a frame, the unit " +
              std::to_string(unit_.slots_per_frame));
    }
    if (plan_.frames.empty()) {
      add("I2", -1, -1, -1, -1, "plan has no frames: expected a cycle of at least one frame");
      shape_ok_ = false;
    }
    if (plan_.projectors != static_cast<int>(unit_.projectors.size()) ||
        plan_.cameras != static_cast<int>(unit_.cameras.size())) {
      add("I2", -1, -1, -1, -1,
          "plan is for " + std::to_string(plan_.projectors) + " projectors and " +
              std::to_string(plan_.cameras) + " cameras, the unit has " +
              std::to_string(unit_.projectors.size()) + " and " +
              std::to_string(unit_.cameras.size()));
      shape_ok_ = false;
    }
    for (std::size_t f = 0; f < plan_.frames.size(); ++f) {
      const auto& frame = plan_.frames[f];
      if (frame.projectors.size() != static_cast<std::size_t>(plan_.projectors)) {
        add("I2", static_cast<std::int64_t>(f), -1, -1, -1,
            "frame has roles for " + std::to_string(frame.projectors.size()) +
                " projectors: expected " + std::to_string(plan_.projectors));
        shape_ok_ = false;
        continue;
      }
      for (std::size_t p = 0; p < frame.projectors.size(); ++p) {
        if (frame.projectors[p].size() != static_cast<std::size_t>(plan_.slots_per_frame)) {
          add("I2", static_cast<std::int64_t>(f), -1, static_cast<int>(p), -1,
              std::to_string(frame.projectors[p].size()) + " slots have a role: expected " +
                  std::to_string(plan_.slots_per_frame) + " (exactly one role per slot)");
          shape_ok_ = false;
        }
      }
    }
  }

  // I2: each role is well formed, and a scanning plan's cycle shows its whole code set.
  void checkCoverage() {
    for (std::size_t f = 0; f < plan_.frames.size(); ++f) {
      const auto& frame = plan_.frames[f];
      for (std::size_t p = 0; p < frame.projectors.size(); ++p) {
        for (std::size_t k = 0; k < frame.projectors[p].size(); ++k) {
          const Slot& s = frame.projectors[p][k];
          const auto fi = static_cast<std::int64_t>(f);
          const int ki = static_cast<int>(k), pi = static_cast<int>(p);
          if (s.role == SlotRole::Display && (s.leds == 0 || s.index < 0))
            add("I2", fi, ki, pi, -1, "display slot needs an LED and a plane index");
          if ((s.role == SlotRole::Pattern || s.role == SlotRole::Complement) &&
              (s.index < 0 || s.index >= plan_.code_patterns))
            add("I2", fi, ki, pi, -1,
                std::string(roleName(s.role)) + " " + std::to_string(s.index) +
                    ": expected a pattern of the code set 0.." +
                    std::to_string(plan_.code_patterns - 1));
        }
      }
    }
    if (plan_.kind == PlanKind::DisplayOnly) return;
    for (int p = 0; p < plan_.projectors; ++p) {
      std::vector<bool> captured(static_cast<std::size_t>(std::max(plan_.code_patterns, 0)));
      for (const auto& frame : plan_.frames)
        for (const auto& t : frame.triggers) {
          if (t.projector != p || t.slot < 0 || t.slot >= plan_.slots_per_frame) continue;
          const Slot& s =
              frame.projectors[static_cast<std::size_t>(p)][static_cast<std::size_t>(t.slot)];
          if (s.role == SlotRole::Pattern && s.index >= 0 && s.index < plan_.code_patterns)
            captured[static_cast<std::size_t>(s.index)] = true;
        }
      for (std::size_t i = 0; i < captured.size(); ++i)
        if (!captured[i])
          add("I2", -1, -1, p, -1,
              "pattern " + std::to_string(i) + " is never captured in the cycle of " +
                  std::to_string(plan_.frames.size()) + " frames: the code set is incomplete");
    }
  }

  // I3: every pattern has its complement in the same frame, within the allowed gap, so the
  // pair adds one flat slot of light at every pixel.
  void checkImperceptibility() {
    for (std::size_t f = 0; f < plan_.frames.size(); ++f) {
      const auto& frame = plan_.frames[f];
      for (std::size_t p = 0; p < frame.projectors.size(); ++p) {
        const auto& slots = frame.projectors[p];
        std::map<int, int> balance;
        for (const auto& s : slots) {
          if (s.role == SlotRole::Pattern) ++balance[s.index];
          if (s.role == SlotRole::Complement) --balance[s.index];
        }
        for (const auto& [index, b] : balance)
          if (b != 0)
            add("I3", static_cast<std::int64_t>(f), -1, static_cast<int>(p), -1,
                "pattern " + std::to_string(index) + " shown " + std::to_string(std::abs(b)) +
                    (b > 0 ? " more times than its complement"
                           : " fewer times than its complement") +
                    " in the frame: the frame's light would show the code");
        for (std::size_t k = 0; k < slots.size(); ++k) {
          if (slots[k].role != SlotRole::Pattern) continue;
          int gap = -1;
          for (std::size_t j = 0; j < slots.size(); ++j)
            if (slots[j].role == SlotRole::Complement && slots[j].index == slots[k].index) {
              const int d = static_cast<int>(j > k ? j - k : k - j);
              if (gap < 0 || d < gap) gap = d;
            }
          if (gap > unit_.max_pair_gap_slots)
            add("I3", static_cast<std::int64_t>(f), static_cast<int>(k), static_cast<int>(p), -1,
                "pattern " + std::to_string(slots[k].index) + " is " + std::to_string(gap) +
                    " slots from its complement: expected at most " +
                    std::to_string(unit_.max_pair_gap_slots));
        }
      }
    }
  }

  // I4: the whole exposure, with the worst trigger latency, inside the captured slot after the
  // mirror settle margin; and only the captured projector lit in it.
  void checkExposures() {
    for (std::size_t f = 0; f < plan_.frames.size(); ++f) {
      const auto fi = static_cast<std::int64_t>(f);
      for (const auto& t : plan_.frames[f].triggers) {
        if (t.camera < 0 || t.camera >= plan_.cameras || t.projector < 0 ||
            t.projector >= plan_.projectors || t.slot < 0 || t.slot >= plan_.slots_per_frame) {
          add("I4", fi, t.slot, t.projector, t.camera,
              "trigger names a camera, projector or slot the unit does not have");
          continue;
        }
        const auto& cam = unit_.cameras[static_cast<std::size_t>(t.camera)];
        const Nanos slot = grid_.slotDuration(t.slot);
        const auto& roles = plan_.frames[f].projectors;
        const Slot& s =
            roles[static_cast<std::size_t>(t.projector)][static_cast<std::size_t>(t.slot)];
        if (!isCaptureRole(s.role))
          add("I4", fi, t.slot, t.projector, t.camera,
              "trigger in a " + std::string(roleName(s.role)) +
                  " slot: expected a pattern, complement, white or black slot");
        for (std::size_t q = 0; q < roles.size(); ++q) {
          const SlotRole other = roles[q][static_cast<std::size_t>(t.slot)].role;
          if (static_cast<int>(q) != t.projector && other != SlotRole::Dark &&
              other != SlotRole::Black)
            add("I4", fi, t.slot, static_cast<int>(q), t.camera,
                "projector " + std::to_string(q) + " shows " + std::string(roleName(other)) +
                    " while camera " + std::to_string(t.camera) + " captures projector " +
                    std::to_string(t.projector) + ": expected dark");
        }
        if (t.offset + cam.trigger_latency_min < unit_.settle)
          add("I4", fi, t.slot, t.projector, t.camera,
              "exposure may start " + us(t.offset + cam.trigger_latency_min) +
                  " into the slot (offset " + us(t.offset) + " + least latency " +
                  us(cam.trigger_latency_min) + "), before the mirror settle margin " +
                  us(unit_.settle));
        const Nanos end = t.offset + cam.trigger_latency_max + t.exposure;
        if (end > slot)
          add("I4", fi, t.slot, t.projector, t.camera,
              "offset " + us(t.offset) + " + worst trigger latency " + us(cam.trigger_latency_max) +
                  " + exposure " + us(t.exposure) + " = " + us(end) + " exceeds the slot " +
                  us(slot));
      }
    }
  }

  // I5: what the projector's controller can do.
  void checkProjectors() {
    const Nanos min_slot = grid_.slotDuration(0) < grid_.slotDuration(plan_.slots_per_frame - 1)
                               ? grid_.slotDuration(0)
                               : grid_.slotDuration(plan_.slots_per_frame - 1);
    for (std::size_t p = 0; p < unit_.projectors.size(); ++p) {
      const auto& pj = unit_.projectors[p];
      const int pi = static_cast<int>(p);
      if (plan_.slots_per_frame > pj.max_planes_per_frame)
        add("I5", -1, -1, pi, -1,
            std::to_string(plan_.slots_per_frame) + " planes a frame: " + pj.controller +
                " takes at most " + std::to_string(pj.max_planes_per_frame));
      if (unit_.frame_rate_hz < pj.min_frame_rate_hz || unit_.frame_rate_hz > pj.max_frame_rate_hz)
        add("I5", -1, -1, pi, -1,
            "frame rate " + std::to_string(unit_.frame_rate_hz) + " Hz: " + pj.controller +
                " accepts " + std::to_string(pj.min_frame_rate_hz) + " to " +
                std::to_string(pj.max_frame_rate_hz) + " Hz");
      const Nanos exposure = pj.plane_exposure.count() == 0 ? min_slot : pj.plane_exposure;
      if (exposure < pj.min_plane_exposure)
        add("I5", -1, -1, pi, -1,
            "plane exposure " + us(exposure) + " is below the controller's minimum " +
                us(pj.min_plane_exposure));
      if (pj.plane_exposure.count() != 0) {
        // Slots differ by up to 1 ns (I1's floor), so "equal to the period" allows that much.
        const bool equal = std::abs((pj.plane_exposure - min_slot).count()) <= 1;
        if (!equal && pj.plane_exposure > min_slot)
          add("I5", -1, -1, pi, -1,
              "plane exposure " + us(pj.plane_exposure) + " is longer than the slot " +
                  us(min_slot));
        else if (!equal && min_slot - pj.plane_exposure < pj.min_dark_gap)
          add("I5", -1, -1, pi, -1,
              "plane exposure " + us(pj.plane_exposure) + " with period " + us(min_slot) +
                  ": expected equal to the period or at least " + us(pj.min_dark_gap) + " shorter");
      }
    }
  }

  // I6: each camera's trigger rate, readout and exposure range, across the cycle's wrap.
  void checkCameras() {
    const Nanos period = grid_.period();
    const auto cycle = static_cast<std::int64_t>(plan_.frames.size());
    for (int c = 0; c < plan_.cameras; ++c) {
      const auto& cam = unit_.cameras[static_cast<std::size_t>(c)];
      struct Shot {
        Nanos at;
        std::int64_t frame;
        int slot;
        Nanos exposure;
      };
      std::vector<Shot> shots;
      for (std::int64_t f = 0; f < cycle; ++f)
        for (const auto& t : plan_.frames[static_cast<std::size_t>(f)].triggers)
          if (t.camera == c && t.slot >= 0 && t.slot < plan_.slots_per_frame)
            shots.push_back({Nanos(f * period.count()) + grid_.slotOffset(t.slot) + t.offset, f,
                             t.slot, t.exposure});
      for (const auto& s : shots) {
        if (s.exposure < cam.min_exposure || s.exposure > cam.max_exposure)
          add("I6", s.frame, s.slot, -1, c,
              "exposure " + us(s.exposure) + ": camera accepts " + us(cam.min_exposure) + " to " +
                  us(cam.max_exposure));
      }
      if (shots.empty()) continue;
      std::sort(shots.begin(), shots.end(), [](auto& a, auto& b) { return a.at < b.at; });
      // floor: a camera rated 1440 frames/s takes a trigger in every 694,444 ns slot.
      const Nanos min_interval(static_cast<std::int64_t>(std::floor(1e9 / cam.max_fps)));
      for (std::size_t i = 0; i < shots.size(); ++i) {
        const Shot& a = shots[i];
        const bool wraps = i + 1 == shots.size();
        const Shot& b = wraps ? shots[0] : shots[i + 1];
        const Nanos gap = wraps ? b.at + Nanos(cycle * period.count()) - a.at : b.at - a.at;
        if (gap < min_interval)
          add("I6", b.frame, b.slot, -1, c,
              "trigger " + us(gap) + " after the previous one: camera's " +
                  std::to_string(cam.max_fps) + " frames/s needs " + us(min_interval));
        if (gap < a.exposure + cam.readout)
          add("I6", b.frame, b.slot, -1, c,
              "trigger " + us(gap) + " after the previous one: exposure " + us(a.exposure) +
                  " + readout " + us(cam.readout) + " do not fit");
      }
    }
  }

  // I7: the task table fits the frame with headroom; real-time tasks only hand off.
  void checkBudgets() {
    const double frame_ns = static_cast<double>(grid_.period().count());
    double worker_ns = 0, realtime_ns = 0;
    std::map<std::string, int> names;
    for (const auto& t : unit_.tasks) {
      if (names[t.name]++ == 1)
        add("I7", -1, -1, -1, -1, "task '" + t.name + "' appears twice: expected unique names");
      if (t.period_frames < 1 || t.budget.count() <= 0) {
        add("I7", -1, -1, -1, -1,
            "task '" + t.name + "': period " + std::to_string(t.period_frames) +
                " frames, budget " + us(t.budget) + ": expected a period >= 1 and a budget > 0");
        continue;
      }
      const double per_frame = static_cast<double>(t.budget.count()) / t.period_frames;
      if (t.thread == TaskThread::Realtime) {
        realtime_ns += per_frame;
        if (t.budget > unit_.max_realtime_task)
          add("I7", -1, -1, -1, -1,
              "real-time task '" + t.name + "' budget " + us(t.budget) + " exceeds " +
                  us(unit_.max_realtime_task) +
                  ": the real-time thread only triggers, hands off scanout and dispatches");
      } else {
        worker_ns += per_frame;
      }
    }
    const double allowed = frame_ns * (1.0 - unit_.budget_headroom);
    const double workers = std::max(unit_.worker_threads, 1);
    char buf[256];
    if (worker_ns > allowed * workers) {
      std::snprintf(
          buf, sizeof buf,
          "worker task budgets add up to %.1f us a frame: %d worker thread(s) with %.0f%% "
          "headroom allow %.1f us",
          worker_ns / 1e3, static_cast<int>(workers), unit_.budget_headroom * 100,
          allowed * workers / 1e3);
      add("I7", -1, -1, -1, -1, buf);
    }
    if (realtime_ns > allowed) {
      std::snprintf(
          buf, sizeof buf,
          "real-time task budgets add up to %.1f us a frame: %.0f%% headroom allows %.1f us",
          realtime_ns / 1e3, unit_.budget_headroom * 100, allowed / 1e3);
      add("I7", -1, -1, -1, -1, buf);
    }
  }

  const SlotPlan& plan_;
  const UnitTiming& unit_;
  FrameGrid grid_;
  bool shape_ok_ = true;
  std::vector<Violation> out_;
};

}  // namespace

std::string Violation::describe() const {
  std::string where;
  if (frame >= 0) where += "frame " + std::to_string(frame) + " ";
  if (slot >= 0) where += "slot " + std::to_string(slot) + " ";
  if (projector >= 0) where += "projector " + std::to_string(projector) + " ";
  if (camera >= 0) where += "camera " + std::to_string(camera) + " ";
  return rule + ": " + where + message;
}

std::vector<Violation> validatePlan(const SlotPlan& plan, const UnitTiming& unit) {
  return Checker(plan, unit).run();
}

Nanos triggerSlack(const CaptureTrigger& t, Nanos slot_duration, const CameraTiming& camera) {
  return slot_duration - (t.offset + camera.trigger_latency_max + t.exposure);
}

}  // namespace procam::sched
