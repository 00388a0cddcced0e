#pragma once
// The test scene procamd shows the walking viewer: a desktop card with broad shapes, a grid and
// grey steps, so that geometric errors (a misplaced line, a seam between projectors) and
// photometric ones (a blend that does not sum to one) are easy to see in the report's pictures.
#include <opencv2/core.hpp>

namespace procam::host {

cv::Mat makeTestCard(cv::Size size);

}  // namespace procam::host
