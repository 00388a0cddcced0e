#include "firmware_host/daemon/report_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

namespace procam::host {
namespace {

cv::Scalar roleColour(sched::SlotRole role) {
  switch (role) {
    case sched::SlotRole::Display:
      return {200, 160, 60};  // blue-ish: the picture
    case sched::SlotRole::Pattern:
      return {40, 40, 220};  // red: a code plane
    case sched::SlotRole::Complement:
      return {60, 140, 240};  // orange: its inverse
    case sched::SlotRole::White:
      return {235, 235, 235};
    case sched::SlotRole::Black:
      return {30, 30, 30};
    case sched::SlotRole::Dark:
      return {110, 110, 110};
  }
  return {255, 0, 255};
}

void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.4) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat drawSlotTimeline(const sched::SlotPlan& plan, const sched::UnitTiming& unit, int frames) {
  frames = std::clamp(frames, 1, 64);
  const int slots = plan.slots_per_frame;
  const int lane_h = 18, gap = 4, left = 90, top = 24;
  const int slot_w = std::max(2, 1200 / (frames * slots));
  const int lanes = plan.projectors + plan.cameras;
  const int width = left + frames * slots * slot_w + 10;
  const int height = top + lanes * (lane_h + gap) + 40;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double slot_ns = 1e9 / (unit.frame_rate_hz > 0 ? unit.frame_rate_hz : 60.0) / slots;

  for (int p = 0; p < plan.projectors; ++p) {
    const int y = top + p * (lane_h + gap);
    const std::string name = p < static_cast<int>(unit.projectors.size())
                                 ? unit.projectors[static_cast<std::size_t>(p)].name
                                 : "projector " + std::to_string(p);
    label(img, name, {4, y + 13});
    for (int f = 0; f < frames; ++f) {
      const auto& fp = plan.frame(f);
      for (int k = 0; k < slots; ++k) {
        const int x = left + (f * slots + k) * slot_w;
        cv::rectangle(
            img, {x, y, slot_w - (slot_w > 3 ? 1 : 0), lane_h},
            roleColour(
                fp.projectors[static_cast<std::size_t>(p)][static_cast<std::size_t>(k)].role),
            cv::FILLED);
      }
    }
  }
  for (int c = 0; c < plan.cameras; ++c) {
    const int y = top + (plan.projectors + c) * (lane_h + gap);
    const std::string name = c < static_cast<int>(unit.cameras.size())
                                 ? unit.cameras[static_cast<std::size_t>(c)].name
                                 : "camera " + std::to_string(c);
    label(img, name, {4, y + 13});
    cv::rectangle(img, {left, y, frames * slots * slot_w, lane_h}, {245, 245, 245}, cv::FILLED);
    for (int f = 0; f < frames; ++f)
      for (const auto& t : plan.frame(f).triggers) {
        if (t.camera != c) continue;
        const double x0 = left + (f * slots + t.slot + t.offset.count() / slot_ns) * slot_w;
        const double w = std::max(1.0, t.exposure.count() / slot_ns * slot_w);
        cv::rectangle(img, cv::Rect(static_cast<int>(x0), y + 2, static_cast<int>(w), lane_h - 4),
                      {20, 150, 20}, cv::FILLED);
      }
  }
  for (int f = 0; f <= frames; ++f) {  // frame boundaries
    const int x = left + f * slots * slot_w;
    cv::line(img, {x, top - 6}, {x, top + lanes * (lane_h + gap)}, {0, 0, 0}, 1);
  }
  const int ly = height - 14;
  int lx = left;
  for (auto role : {sched::SlotRole::Display, sched::SlotRole::Pattern, sched::SlotRole::Complement,
                    sched::SlotRole::White, sched::SlotRole::Black, sched::SlotRole::Dark}) {
    cv::rectangle(img, {lx, ly - 10, 12, 12}, roleColour(role), cv::FILLED);
    cv::rectangle(img, {lx, ly - 10, 12, 12}, {0, 0, 0}, 1);
    const std::string name(sched::roleName(role));
    label(img, name, {lx + 16, ly});
    lx += 24 + static_cast<int>(name.size()) * 8;
  }
  cv::rectangle(img, {lx, ly - 10, 12, 12}, {20, 150, 20}, cv::FILLED);
  label(img, "exposure", {lx + 16, ly});
  label(img, std::to_string(frames) + " frames x " + std::to_string(slots) + " slots", {left, 14});
  return img;
}

cv::Mat drawLatencyHistogram(const sched::LatencyHistogram& h) {
  const int width = 720, height = 300, left = 50, bottom = 40, top = 30;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (h.count() == 0) {
    label(img, "no wake-ups recorded", {left, height / 2}, 0.6);
    return img;
  }
  const int max_us = std::max(10, static_cast<int>(std::ceil(h.maxUs())) + 1);
  const int plot_w = width - left - 20, plot_h = height - top - bottom;
  const int per_px = std::max(1, (max_us + plot_w - 1) / plot_w);
  const int bars = (max_us + per_px - 1) / per_px;
  std::vector<double> counts(static_cast<std::size_t>(bars), 0.0);
  for (int us = 0; us < max_us; ++us) counts[static_cast<std::size_t>(us / per_px)] += h.bucket(us);
  const double peak = std::log10(1.0 + *std::max_element(counts.begin(), counts.end()));
  const double bar_w = static_cast<double>(plot_w) / bars;
  for (int b = 0; b < bars; ++b) {
    const double v = std::log10(1.0 + counts[static_cast<std::size_t>(b)]) / peak;
    const int hgt = static_cast<int>(v * plot_h);
    cv::rectangle(img,
                  cv::Rect(left + static_cast<int>(b * bar_w), top + plot_h - hgt,
                           std::max(1, static_cast<int>(bar_w)), hgt),
                  {180, 110, 40}, cv::FILLED);
  }
  auto mark = [&](double us, const char* what, cv::Scalar colour) {
    const int x = left + static_cast<int>(us / per_px * bar_w);
    cv::line(img, {x, top}, {x, top + plot_h}, colour, 1);
    char text[64];
    std::snprintf(text, sizeof text, "%s %.0f us", what, us);
    label(img, text, {std::min(x + 3, width - 110), top + 12 + (what[0] == 'm' ? 14 : 0)});
  };
  mark(h.percentileUs(0.99), "p99", {0, 0, 200});
  mark(h.maxUs(), "max", {0, 120, 0});
  cv::line(img, {left, top + plot_h}, {left + plot_w, top + plot_h}, {0, 0, 0}, 1);
  for (int i = 0; i <= 4; ++i) {
    const double us = max_us * i / 4.0;
    const int x = left + static_cast<int>(plot_w * i / 4.0);
    label(img, std::to_string(static_cast<int>(us)), {x - 8, top + plot_h + 16});
  }
  label(img, "wake latency (us), count on a log scale; " + h.summary(), {left, height - 6}, 0.38);
  return img;
}

}  // namespace procam::host
