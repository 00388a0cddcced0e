#include "render/stereo.hpp"

namespace procam::render {

StereoEyes stereoEyes(const PinholeView& head, double ipd) {
  // An eye at x (along the head's own x axis) sees X_eye = X_head - (x, 0, 0) = R X + (T - x e_x).
  auto shifted = [&](double x) {
    PinholeView v = head;
    v.world_to_device[3][0] -= x;
    return v;
  };
  return {shifted(-0.5 * ipd), shifted(0.5 * ipd)};
}

}  // namespace procam::render
