#include "firmware_host/daemon/test_card.hpp"

#include <opencv2/imgproc.hpp>

namespace procam::host {

cv::Mat makeTestCard(cv::Size size) {
  // Mid-grey ground rather than black: covered pixels need light for the viewer's figures, and
  // levels near 0 say little about a display's error.
  cv::Mat card(size, CV_8UC3, cv::Scalar(150, 140, 130));
  const int w = size.width, h = size.height;
  const int step = std::max(8, w / 16);
  for (int x = step; x < w; x += step) cv::line(card, {x, 0}, {x, h}, {90, 90, 90}, 1, cv::LINE_AA);
  for (int y = step; y < h; y += step) cv::line(card, {0, y}, {w, y}, {90, 90, 90}, 1, cv::LINE_AA);
  // Grey steps along the bottom.
  const int steps = 8;
  for (int i = 0; i < steps; ++i) {
    const int v = 40 + i * (215 / (steps - 1));
    cv::rectangle(card, cv::Rect(i * w / steps, h * 5 / 6, w / steps, h / 6), cv::Scalar::all(v),
                  cv::FILLED);
  }
  cv::circle(card, {w / 2, h * 5 / 12}, h / 4, {60, 170, 230}, cv::FILLED, cv::LINE_AA);
  cv::circle(card, {w / 2, h * 5 / 12}, h / 4, {30, 30, 30}, 2, cv::LINE_AA);
  cv::rectangle(card, cv::Rect(w / 12, h / 8, w / 5, h / 4), {200, 120, 60}, cv::FILLED);
  cv::putText(card, "procam", {w * 5 / 8, h / 4}, cv::FONT_HERSHEY_DUPLEX, h / 260.0,
              {240, 240, 240}, 2, cv::LINE_AA);
  // Smooth the edges slightly: the eye samples the display at its own pixels, and a hard
  // one-pixel edge would measure the resampling, not the display.
  cv::GaussianBlur(card, card, {0, 0}, 0.8);
  return card;
}

}  // namespace procam::host
