#pragma once
// Stereo for a tracked viewer wearing shutter glasses: two eyes, pass 1 (and with it pass 2, since
// each projector's image is the surface textured from one eye) rendered per eye, shown
// frame-sequentially: projector frame f carries the left eye's image when f is even, the right
// eye's when it is odd, and the glasses follow the projector's frame-start edge (the DLPC350's
// TRIG_OUT_2, or the VSYNC the frame lock already follows). Why whole frames and not slots within
// one frame: the hidden patterns of a frame must add up to flat light for both eyes (I3), the
// dithering and the bit-plane order stay those of mono frames, and glasses switch at tens of
// microseconds, not in the 694 us of one slot. The cost is 30 Hz per eye from a 60 Hz projector
// (the seed's projectors; 120 Hz projectors give 60 Hz per eye).
#include <cstdint>

#include "render/pinhole_view.hpp"

namespace procam::render {

enum class Eye { kLeft, kRight };

struct StereoEyes {
  PinholeView left, right;
  const PinholeView& of(Eye e) const { return e == Eye::kLeft ? left : right; }
};

// The two eyes of a tracked head: `head` is the cyclopean view (between the eyes, as a tracker
// reports it); each eye is that view moved by half the interpupillary distance along the view's
// own x axis (right in the image), with the same orientation and intrinsics. Parallel axes are
// right here: the projectors re-project each eye's image onto the real surface, so no off-axis
// screen frustum is needed. `ipd` in world units (63 mm is the adult mean, Dodgson 2004).
StereoEyes stereoEyes(const PinholeView& head, double ipd);

// Frame-sequential order: even frames the left eye, odd frames the right.
inline Eye eyeOfFrame(std::int64_t frame) {
  return (frame % 2 == 0) ? Eye::kLeft : Eye::kRight;
}

}  // namespace procam::render
