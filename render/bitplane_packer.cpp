#include "render/bitplane_packer.hpp"

#include <algorithm>
#include <cmath>

#include "render/plane_order.hpp"

namespace procam::render {
namespace {

// Bayer's ordered-dither matrix, 8x8 (Bayer 1973): thresholds spread so every 2^k block
// holds an even share of them.
constexpr int kBayer8[64] = {0,  32, 8,  40, 2,  34, 10, 42, 48, 16, 56, 24, 50, 18, 58, 26,
                             12, 44, 4,  36, 14, 46, 6,  38, 60, 28, 52, 20, 62, 30, 54, 22,
                             3,  35, 11, 43, 1,  33, 9,  41, 51, 19, 59, 27, 49, 17, 57, 25,
                             15, 47, 7,  39, 13, 45, 5,  37, 63, 31, 55, 23, 61, 29, 53, 21};
// Per-frame advance of the threshold index: odd, so it is coprime with 64 and a pixel visits
// all 64 thresholds in 64 frames; near 64/phi so consecutive frames differ a lot.
constexpr int kTemporalStep = 37;

std::string bayerGlsl() {
  std::string s = "const int kBayer[64] = int[64](";
  for (int i = 0; i < 64; ++i) s += std::to_string(kBayer8[i]) + (i < 63 ? "," : ");\n");
  return s;
}

const char* const kFsHead = R"(#version 300 es
precision highp float;
precision highp int;
precision highp usampler2D;
)";

const char* const kFsBody = R"(
uniform sampler2D drive;
uniform usampler2D codes;
uniform int has_codes;
uniform int slot_count;
uniform ivec3 slot[24];        // role, group, index
uniform ivec2 place[24];       // channel (0 R, 1 G, 2 B), bit
uniform int group_count;
uniform ivec3 group_mask[8];   // image channels of each LED group (their mean is shown)
uniform ivec2 group_ne[8];     // display planes n, embedded planes e
uniform int frame_phase;       // (37 * frame) mod 64
uniform ivec2 origin;
out vec4 frag;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy) - origin;
  // Integer drive codes (exact: the texture holds 8-bit values), so the GPU and quantizeLevel()
  // agree bit for bit whatever the float rounding of either.
  ivec3 k = ivec3(floor(texelFetch(drive, p, 0).rgb * 255.0 + 0.5));
  uint code = has_codes != 0 ? texelFetch(codes, p, 0).r : 0u;
  int b = kBayer[(p.y & 7) * 8 + (p.x & 7)];
  int ti = (b + frame_phase) & 63;
  int level[8];
  int coded[8];
  for (int g = 0; g < group_count; ++g) {
    int n = group_ne[g].x, e = group_ne[g].y;
    // level = e + floor(v (n - e) + t), v = sum / (255 c), t = (2 ti + 1) / 128, in integers.
    int c = group_mask[g].x + group_mask[g].y + group_mask[g].z;
    ivec3 km = k * group_mask[g];
    int sum = km.r + km.g + km.b;
    int num = sum * (n - e) * 128 + (2 * ti + 1) * 255 * c;
    level[g] = clamp(e + num / (255 * 128 * c), e, n);
    coded[g] = 0;
  }
  for (int k = 0; k < slot_count; ++k) {
    if (slot[k].x == 6) coded[slot[k].y] += int((code >> uint(slot[k].z)) & 1u);
  }
  ivec3 bytes = ivec3(0);
  for (int k = 0; k < slot_count; ++k) {
    int role = slot[k].x;
    int on = 0;
    if (role == 0) on = slot[k].z < level[slot[k].y] - coded[slot[k].y] ? 1 : 0;
    else if (role == 1 || role == 6) on = int((code >> uint(slot[k].z)) & 1u);
    else if (role == 2) on = 1 - int((code >> uint(slot[k].z)) & 1u);
    else if (role == 3) on = 1;
    if (on != 0) {
      int c = place[k].x;
      int bit = 1 << place[k].y;
      if (c == 0) bytes.r |= bit;
      else if (c == 1) bytes.g |= bit;
      else bytes.b |= bit;
    }
  }
  frag = vec4(vec3(bytes) / 255.0, 1.0);
}
)";

}  // namespace

int PackedSlotTable::groupOf(std::uint8_t leds) const {
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (groups[g].leds == leds) return static_cast<int>(g);
  return -1;
}

std::expected<PackedSlotTable, std::string> PackedSlotTable::make(
    const std::vector<sched::Slot>& slots) {
  if (slots.size() > static_cast<std::size_t>(kVideoPlanes))
    return std::unexpected("packer: frame has " + std::to_string(slots.size()) +
                           " slots, expected at most 24 (one 24-bit video frame)");
  PackedSlotTable t;
  t.slots.resize(slots.size());
  auto group = [&](std::uint8_t leds) -> std::expected<int, std::string> {
    const int g = t.groupOf(leds);
    if (g >= 0) return g;
    if (t.groups.size() == static_cast<std::size_t>(kMaxLedGroups))
      return std::unexpected("packer: more than 8 LED groups");
    t.groups.push_back({leds, 0, 0});
    return static_cast<int>(t.groups.size() - 1);
  };
  auto has = [&](sched::SlotRole role, int index) {
    return std::any_of(slots.begin(), slots.end(),
                       [&](const sched::Slot& s) { return s.role == role && s.index == index; });
  };
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const sched::Slot& s = slots[k];
    Entry& e = t.slots[k];
    const std::string where =
        "packer: slot " + std::to_string(k) + " (" + std::string(sched::roleName(s.role)) + ")";
    switch (s.role) {
      case sched::SlotRole::Display: {
        if (s.leds == 0) return std::unexpected(where + ": no LED set, expected one or more");
        auto g = group(s.leds);
        if (!g) return std::unexpected(g.error());
        e = {Display, *g, s.index};
        ++t.groups[static_cast<std::size_t>(*g)].display;
        break;
      }
      case sched::SlotRole::Pattern:
      case sched::SlotRole::Complement: {
        if (s.index < 0 || s.index >= 32)
          return std::unexpected(where + ": pattern " + std::to_string(s.index) +
                                 ", expected 0..31 (bits of the code word)");
        const bool paired = has(s.role == sched::SlotRole::Pattern ? sched::SlotRole::Complement
                                                                   : sched::SlotRole::Pattern,
                                s.index);
        if (s.role == sched::SlotRole::Complement && !paired)
          return std::unexpected(where + ": complement of pattern " + std::to_string(s.index) +
                                 " without its pattern in the frame");
        if (s.role == sched::SlotRole::Complement) {
          e = {Complement, -1, s.index};
        } else if (paired) {
          e = {Pattern, -1, s.index};
        } else {
          if (s.leds == 0) return std::unexpected(where + ": embedded pattern without an LED");
          auto g = group(s.leds);
          if (!g) return std::unexpected(g.error());
          e = {Embedded, *g, s.index};
          ++t.groups[static_cast<std::size_t>(*g)].embedded;
        }
        break;
      }
      case sched::SlotRole::White:
        e = {White, -1, 0};
        break;
      case sched::SlotRole::Black:
        e = {Black, -1, 0};
        break;
      case sched::SlotRole::Dark:
        e = {Dark, -1, 0};
        break;
    }
  }
  // Display indices of each group must be 0..n-1, once each: the thermometer code relies on it.
  for (std::size_t g = 0; g < t.groups.size(); ++g) {
    std::vector<int> seen(static_cast<std::size_t>(t.groups[g].display), 0);
    for (std::size_t k = 0; k < t.slots.size(); ++k) {
      const Entry& e = t.slots[k];
      if (e.role != Display || e.group != static_cast<int>(g)) continue;
      if (e.index < 0 || e.index >= t.groups[g].display ||
          seen[static_cast<std::size_t>(e.index)]++)
        return std::unexpected("packer: slot " + std::to_string(k) + ": display index " +
                               std::to_string(e.index) + " of LED " +
                               sched::ledName(t.groups[g].leds) + ", expected each of 0.." +
                               std::to_string(t.groups[g].display - 1) + " once");
    }
    if (t.groups[g].embedded > t.groups[g].display)
      return std::unexpected("packer: LED " + sched::ledName(t.groups[g].leds) + " has " +
                             std::to_string(t.groups[g].embedded) + " embedded code planes but " +
                             std::to_string(t.groups[g].display) +
                             " display planes, expected at least as many display planes");
  }
  return t;
}

double embeddingRangeLoss(const PackedSlotTable::Group& g) {
  const int total = g.display + g.embedded;
  return total > 0 ? 2.0 * g.embedded / total : 0.0;
}

int quantizeLevel(const std::array<std::uint8_t, 3>& rgb, int x, int y, std::int64_t frame,
                  const PackedSlotTable::Group& g) {
  const int b = kBayer8[(y & 7) * 8 + (x & 7)];
  const int phase = static_cast<int>((kTemporalStep * (frame & 63)) & 63);
  const int ti = (b + phase) & 63;
  const bool r = g.leds & sched::kLedRed, gr = g.leds & sched::kLedGreen,
             bl = g.leds & sched::kLedBlue;
  const int c = int(r) + int(gr) + int(bl);
  if (c == 0) return g.embedded;
  const int sum = (r ? rgb[0] : 0) + (gr ? rgb[1] : 0) + (bl ? rgb[2] : 0);
  const int n = g.display, e = g.embedded;
  const int num = sum * (n - e) * 128 + (2 * ti + 1) * 255 * c;
  return std::clamp(e + num / (255 * 128 * c), e, n);
}

std::expected<BitplanePacker, std::string> BitplanePacker::create() {
  const std::string fs = std::string(kFsHead) + bayerGlsl() + kFsBody;
  auto p = GlProgram::build("bit-plane packer", kFullscreenVertexShader, fs);
  if (!p) return std::unexpected(p.error());
  BitplanePacker b;
  b.program_ = std::move(*p);
  b.vao_ = genVertexArray();
  auto z = uploadWords(cv::Mat(1, 1, CV_32SC1, cv::Scalar(0)));
  if (!z) return std::unexpected(z.error());
  b.zero_codes_ = std::move(*z);
  return b;
}

void BitplanePacker::draw(const Texture2D& drive, const Texture2D* codes,
                          const PackedSlotTable& table, std::int64_t frame, const RenderTarget& out,
                          cv::Rect viewport) const {
  glBindFramebuffer(GL_FRAMEBUFFER, out.fbo.get());
  glViewport(viewport.x, viewport.y, viewport.width, viewport.height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  program_.use();
  glUniform1i(program_.uniform("drive"), 0);
  glUniform1i(program_.uniform("codes"), 1);
  bindTexture(0, drive);
  // The sampler must have a texture of its type bound even when unused.
  bindTexture(1, codes != nullptr ? *codes : zero_codes_);
  glUniform1i(program_.uniform("has_codes"), codes != nullptr ? 1 : 0);
  GLint slot_data[24 * 3] = {}, place_data[24 * 2] = {};
  for (std::size_t k = 0; k < table.slots.size(); ++k) {
    slot_data[3 * k] = table.slots[k].role;
    slot_data[3 * k + 1] = std::max(table.slots[k].group, 0);
    slot_data[3 * k + 2] = table.slots[k].index;
    const PlaneLocation loc = planeLocation(static_cast<int>(k));
    place_data[2 * k] = static_cast<int>(loc.channel);
    place_data[2 * k + 1] = loc.bit;
  }
  GLint masks[kMaxLedGroups * 3] = {};
  GLint ne[kMaxLedGroups * 2] = {};
  for (std::size_t g = 0; g < table.groups.size(); ++g) {
    const std::uint8_t leds = table.groups[g].leds;
    masks[3 * g] = (leds & sched::kLedRed) ? 1 : 0;
    masks[3 * g + 1] = (leds & sched::kLedGreen) ? 1 : 0;
    masks[3 * g + 2] = (leds & sched::kLedBlue) ? 1 : 0;
    ne[2 * g] = table.groups[g].display;
    ne[2 * g + 1] = table.groups[g].embedded;
  }
  glUniform1i(program_.uniform("slot_count"), static_cast<GLint>(table.slots.size()));
  glUniform3iv(program_.uniform("slot"), 24, slot_data);
  glUniform2iv(program_.uniform("place"), 24, place_data);
  glUniform1i(program_.uniform("group_count"), static_cast<GLint>(table.groups.size()));
  glUniform3iv(program_.uniform("group_mask"), kMaxLedGroups, masks);
  glUniform2iv(program_.uniform("group_ne"), kMaxLedGroups, ne);
  glUniform1i(program_.uniform("frame_phase"),
              static_cast<GLint>((kTemporalStep * (frame & 63)) & 63));
  glUniform2i(program_.uniform("origin"), viewport.x, viewport.y);
  drawFullscreen(vao_);
}

}  // namespace procam::render
