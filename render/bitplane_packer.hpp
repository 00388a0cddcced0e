#pragma once
// Quantisation of a drive image into a frame's display slots, and packing of all of the frame's
// binary planes (display, pattern, complement, white, black, dark) into the 24-bit video frame the
// projector receives (bit k = slot k, plane_order.hpp). On the GPU, one fragment per pixel.
//
// Display planes have equal time (DLP pattern mode), so the light of an LED group (the display
// slots sharing one LED set) is the number of its planes lit. A drive level l in [0, 1] becomes
// q = floor(l * n + t) of n planes (computed in integers from the 8-bit drive codes), t an
// ordered-dither threshold (8x8 Bayer matrix: spatial dither) whose index advances by 37 (mod 64)
// every frame (temporal dither: over 64 frames each pixel sees every threshold), which hides the
// contouring of few levels. The planes with display index < q are lit (thermometer code), so
// decoding = counting lit planes.
//
// Patterns: a pattern slot whose complement is in the same frame is a hidden pair (the 1998
// scheme): pattern shows code bit p, complement its inverse, and together they add one plane of
// light at every pixel (I3). A pattern slot without its complement in the frame is embedded
// (Cotting et al. 2004, the seed's Figure 6 idea in slot form): it shows the code bit, and is
// counted as one of its LED group's planes, so the display planes make up the difference. With e
// embedded planes in a group of n display planes the image keeps levels e..n of n+e, and gives up
// 2e/(n+e) of its range (embeddingRangeLoss()).
#include <array>
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include "render/gl_program.hpp"
#include "render/gl_texture.hpp"
#include "sched/slot_plan.hpp"

namespace procam::render {

inline constexpr int kMaxLedGroups = 8;

// One projector's frame plan reduced to what the shader needs.
struct PackedSlotTable {
  enum Role : int {
    Display = 0,
    Pattern = 1,
    Complement = 2,
    White = 3,
    Black = 4,
    Dark = 5,
    Embedded = 6
  };
  struct Entry {
    int role = Dark;
    int group = -1;  // LED group of display and embedded slots
    int index = 0;   // display index within the group, or pattern number
  };
  struct Group {
    std::uint8_t leds = 0;
    int display = 0;   // n: display planes
    int embedded = 0;  // e: embedded code planes
  };
  std::vector<Entry> slots;
  std::vector<Group> groups;

  // Checks roles, indices (display indices 0..n-1 once each per group, patterns < 32).
  static std::expected<PackedSlotTable, std::string> make(const std::vector<sched::Slot>& slots);
  int groupOf(std::uint8_t leds) const;
};

// Fraction of a group's light range given up to embedded code planes (0 without).
double embeddingRangeLoss(const PackedSlotTable::Group& group);

// The quantiser in integers, exactly as the GPU runs it (tests and simulators use this one): the
// level of a group at pixel (x, y) of `frame` for 8-bit drive codes R, G, B.
int quantizeLevel(const std::array<std::uint8_t, 3>& rgb, int x, int y, std::int64_t frame,
                  const PackedSlotTable::Group& g);

class BitplanePacker {
 public:
  static std::expected<BitplanePacker, std::string> create();

  // drive: RGBA8 drive levels (the composite's output), codes: R32UI code words (bit p =
  // pattern p) or null (all zero). Writes the packed frame into `out` at `viewport` (one
  // projector's region of the scanout atlas).
  void draw(const Texture2D& drive, const Texture2D* codes, const PackedSlotTable& table,
            std::int64_t frame, const RenderTarget& out, cv::Rect viewport) const;

 private:
  GlProgram program_;
  GlVertexArray vao_;
  Texture2D zero_codes_;
};

}  // namespace procam::render
