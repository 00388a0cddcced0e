#include "firmware_host/display/display_packing.hpp"

#include <algorithm>
#include <array>
#include <unordered_map>

#include "render/bitplane_packer.hpp"
#include "render/plane_order.hpp"

namespace procam::unit {

namespace {
// What both packers take: a BGR drive image and, optionally, code words of its size.
std::expected<void, std::string> checkPackInputs(const cv::Mat& drive, const cv::Mat& codes) {
  if (drive.type() != CV_8UC3 || drive.empty())
    return std::unexpected("pack: drive image: expected a non-empty CV_8UC3 (BGR drive levels)");
  if (!codes.empty() && (codes.type() != CV_32SC1 || codes.size() != drive.size()))
    return std::unexpected("pack: code words: expected CV_32SC1 of the drive image's size " +
                           std::to_string(drive.cols) + "x" + std::to_string(drive.rows));
  return {};
}
}  // namespace

std::uint32_t rendererPlaneWord(const cv::Mat& frame, int x, int y) {
  const std::uint8_t* px = frame.ptr<std::uint8_t>(y) + x * frame.channels();
  std::uint32_t word = 0;
  for (int k = 0; k < render::kVideoPlanes; ++k) {
    const render::PlaneLocation loc = render::planeLocation(k);
    word |= static_cast<std::uint32_t>((px[static_cast<int>(loc.channel)] >> loc.bit) & 1u) << k;
  }
  return word;
}

cv::Mat rendererFrameWords(const cv::Mat& frame) {
  // A byte's bits land in fixed slots: one table per channel turns a byte into its slots' bits,
  // so a pixel is three look-ups (rendererPlaneWord per pixel loops over the 24 planes).
  std::array<std::array<std::uint32_t, 256>, 4> lut{};
  for (int k = 0; k < render::kVideoPlanes; ++k) {
    const render::PlaneLocation loc = render::planeLocation(k);
    for (int v = 0; v < 256; ++v)
      if ((v >> loc.bit) & 1)
        lut[static_cast<std::size_t>(loc.channel)][static_cast<std::size_t>(v)] |= 1u << k;
  }
  const int ch = frame.channels();
  cv::Mat words(frame.size(), CV_32SC1);
  for (int y = 0; y < frame.rows; ++y) {
    const std::uint8_t* px = frame.ptr<std::uint8_t>(y);
    auto* row = words.ptr<std::uint32_t>(y);
    for (int x = 0; x < frame.cols; ++x, px += ch) {
      std::uint32_t w = 0;
      for (int c = 0; c < std::min(ch, 4); ++c) w |= lut[static_cast<std::size_t>(c)][px[c]];
      row[x] = w;
    }
  }
  return words;
}

std::expected<cv::Mat, std::string> packDriveImage(const cv::Mat& drive,
                                                   const std::vector<sched::Slot>& slots,
                                                   std::int64_t frame, const cv::Mat& codes) {
  if (auto ok = checkPackInputs(drive, codes); !ok) return std::unexpected(ok.error());
  auto table = render::PackedSlotTable::make(slots);
  if (!table) return std::unexpected(table.error());
  using Role = render::PackedSlotTable::Role;
  const std::size_t groups = table->groups.size();
  cv::Mat out(drive.size(), CV_8UC4);
  std::array<int, render::kMaxLedGroups> level{}, coded{};
  for (int y = 0; y < drive.rows; ++y) {
    const auto* d = drive.ptr<cv::Vec3b>(y);
    const auto* c = codes.empty() ? nullptr : codes.ptr<std::uint32_t>(y);
    auto* o = out.ptr<cv::Vec4b>(y);
    for (int x = 0; x < drive.cols; ++x) {
      const std::array<std::uint8_t, 3> rgb = {d[x][2], d[x][1], d[x][0]};
      const std::uint32_t code = c ? c[x] : 0u;
      for (std::size_t g = 0; g < groups; ++g) {
        level[g] = render::quantizeLevel(rgb, x, y, frame, table->groups[g]);
        coded[g] = 0;
      }
      for (const auto& e : table->slots)
        if (e.role == Role::Embedded)
          coded[static_cast<std::size_t>(e.group)] += (code >> e.index) & 1u;
      cv::Vec4b bytes(0, 0, 0, 255);
      for (std::size_t k = 0; k < table->slots.size(); ++k) {
        const auto& e = table->slots[k];
        bool on = false;
        switch (e.role) {
          case Role::Display:
            on = e.index < level[static_cast<std::size_t>(e.group)] -
                               coded[static_cast<std::size_t>(e.group)];
            break;
          case Role::Pattern:
          case Role::Embedded:
            on = (code >> e.index) & 1u;
            break;
          case Role::Complement:
            on = !((code >> e.index) & 1u);
            break;
          case Role::White:
            on = true;
            break;
          default:
            break;
        }
        if (!on) continue;
        const render::PlaneLocation loc = render::planeLocation(static_cast<int>(k));
        bytes[static_cast<int>(loc.channel)] |= static_cast<std::uint8_t>(1u << loc.bit);
      }
      o[x] = bytes;
    }
  }
  return out;
}

namespace {

// Drive codes (R, G, B) whose sum over the LED group's channels is `sum`: quantizeLevel depends
// on that sum only, so the table below can be filled by quantizeLevel itself.
std::array<std::uint8_t, 3> rgbWithSum(int sum, std::uint8_t leds) {
  std::array<std::uint8_t, 3> rgb{};
  const std::array<std::uint8_t, 3> bits = {sched::kLedRed, sched::kLedGreen, sched::kLedBlue};
  for (std::size_t c = 0; c < 3; ++c) {
    if (!(leds & bits[c])) continue;
    const int v = std::min(sum, 255);
    rgb[c] = static_cast<std::uint8_t>(v);
    sum -= v;
  }
  return rgb;
}

constexpr int kSums = 3 * 255 + 1;

// The level of an LED group per dither cell ((y & 7) * 8 + (x & 7)) and drive sum, filled by
// render::quantizeLevel itself. The dither repeats every 64 frames (bitplane_packer.hpp: the
// threshold index advances by 37 mod 64 a frame), so a table serves every frame of its phase;
// they are kept per thread (the packer's callers each run on one) for the group's LEDs, n and e.
const std::vector<std::uint8_t>& levelTable(const render::PackedSlotTable::Group& g,
                                            std::int64_t frame) {
  thread_local std::unordered_map<std::uint64_t, std::vector<std::uint8_t>> tables;
  const std::uint64_t key = (static_cast<std::uint64_t>(g.leds) << 48) |
                            (static_cast<std::uint64_t>(g.display & 0xffff) << 32) |
                            (static_cast<std::uint64_t>(g.embedded & 0xffff) << 16) |
                            static_cast<std::uint64_t>(frame & 63);
  auto [it, fresh] = tables.try_emplace(key);
  if (fresh) {
    it->second.resize(64 * kSums);
    for (int cell = 0; cell < 64; ++cell)
      for (int sum = 0; sum < kSums; ++sum)
        it->second[static_cast<std::size_t>(cell * kSums + sum)] = static_cast<std::uint8_t>(
            render::quantizeLevel(rgbWithSum(sum, g.leds), cell & 7, cell >> 3, frame, g));
  }
  return it->second;
}

// The code bits a frame's slots look at, gathered into a small index: what the coded slots add
// to a pixel's word and how many of the group's planes its embedded codes take depend on those
// bits alone, so both are tables over them (at most kMaxCodeBits of them; plans use one or two).
constexpr int kMaxCodeBits = 6;

struct CodeTables {
  std::array<int, kMaxCodeBits> index{};  // bit i of the compact value is code bit index[i]
  int bits = 0;
  std::vector<std::uint32_t> word;  // [compact]: the coded slots' bits
  std::vector<int> embedded;        // [compact]: the group's planes the embedded codes take
  std::uint32_t compact(std::uint32_t code) const {
    std::uint32_t v = 0;
    for (int i = 0; i < bits; ++i) v |= ((code >> index[static_cast<std::size_t>(i)]) & 1u) << i;
    return v;
  }
};

// Every frame's packing of one LED group (the plans' usual case), by tables: the same words as
// the general loop below, for a fraction of its time. False (nothing written) when the frame's
// slots look at more code bits than the tables take.
template <typename CodeSlot>
bool packOneGroup(const cv::Mat& drive, const cv::Mat& codes, bool r, bool g, bool b,
                  const std::vector<std::uint8_t>& level, const std::vector<std::uint32_t>& lit,
                  const std::vector<std::uint32_t>& embed, const std::vector<CodeSlot>& coded,
                  std::uint32_t white, cv::Mat& out) {
  CodeTables t;
  auto add = [&](std::uint32_t bit_index) {
    for (int i = 0; i < t.bits; ++i)
      if (t.index[static_cast<std::size_t>(i)] == static_cast<int>(bit_index)) return true;
    if (t.bits == kMaxCodeBits) return false;
    t.index[static_cast<std::size_t>(t.bits++)] = static_cast<int>(bit_index);
    return true;
  };
  for (const CodeSlot& s : coded)
    if (!add(static_cast<std::uint32_t>(s.index))) return false;
  for (std::uint32_t m : embed)
    if (!add(static_cast<std::uint32_t>(__builtin_ctz(m)))) return false;
  const std::size_t n = std::size_t{1} << t.bits;
  t.word.assign(n, 0u);
  t.embedded.assign(n, 0);
  for (std::uint32_t v = 0; v < n; ++v) {
    std::uint32_t code = 0;  // a code with the compact value v
    for (int i = 0; i < t.bits; ++i)
      if (v & (1u << i)) code |= 1u << t.index[static_cast<std::size_t>(i)];
    for (const CodeSlot& s : coded)
      if ((((code >> s.index) & 1u) != 0) != s.inverted) t.word[v] |= s.bit;
    for (std::uint32_t m : embed) t.embedded[v] += (code & m) ? 1 : 0;
  }
  const int top = static_cast<int>(lit.size()) - 1;
  for (int y = 0; y < drive.rows; ++y) {
    const auto* d = drive.ptr<cv::Vec3b>(y);
    const auto* c = codes.empty() ? nullptr : codes.ptr<std::uint32_t>(y);
    auto* o = out.ptr<std::uint32_t>(y);
    const std::uint8_t* row_level = level.data() + static_cast<std::size_t>((y & 7) << 3) * kSums;
    for (int x = 0; x < drive.cols; ++x) {
      const std::uint32_t v = c ? t.compact(c[x]) : 0u;
      const int sum = (r ? d[x][2] : 0) + (g ? d[x][1] : 0) + (b ? d[x][0] : 0);
      const int taken = t.embedded[v];
      const int q =
          row_level[static_cast<std::size_t>(x & 7) * kSums + static_cast<std::size_t>(sum)] -
          taken;
      o[x] = white | t.word[v] | lit[static_cast<std::size_t>(std::clamp(q, 0, top))];
    }
  }
  return true;
}

}  // namespace

std::expected<cv::Mat, std::string> packDriveWords(const cv::Mat& drive,
                                                   const std::vector<sched::Slot>& slots,
                                                   std::int64_t frame, const cv::Mat& codes) {
  cv::Mat out;
  if (auto r = packDriveWordsInto(drive, slots, frame, codes, out); !r)
    return std::unexpected(r.error());
  return out;
}

std::expected<void, std::string> packDriveWordsInto(const cv::Mat& drive,
                                                    const std::vector<sched::Slot>& slots,
                                                    std::int64_t frame, const cv::Mat& codes,
                                                    cv::Mat& out) {
  if (auto ok = checkPackInputs(drive, codes); !ok) return std::unexpected(ok.error());
  auto table = render::PackedSlotTable::make(slots);
  if (!table) return std::unexpected(table.error());
  if (table->slots.size() > static_cast<std::size_t>(render::kVideoPlanes))
    return std::unexpected("pack: " + std::to_string(table->slots.size()) +
                           " slots, expected at most " + std::to_string(render::kVideoPlanes) +
                           " (one 24-bit video frame)");
  using Role = render::PackedSlotTable::Role;
  struct Group {
    bool r = false, g = false, b = false;
    const std::vector<std::uint8_t>* level = nullptr;  // levelTable()
    std::vector<std::uint32_t> lit;    // [q]: the group's display slots with index < q
    std::vector<std::uint32_t> embed;  // code bit p counts as one of the group's planes (masks)
  };
  std::vector<Group> groups(table->groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& tg = table->groups[g];
    Group& G = groups[g];
    G.r = tg.leds & sched::kLedRed, G.g = tg.leds & sched::kLedGreen,
    G.b = tg.leds & sched::kLedBlue;
    G.level = &levelTable(tg, frame);
    G.lit.assign(static_cast<std::size_t>(tg.display) + 1, 0u);
  }
  std::uint32_t white = 0;
  struct CodeSlot {
    std::uint32_t bit;
    int index;
    bool inverted;
  };
  std::vector<CodeSlot> coded;
  for (std::size_t k = 0; k < table->slots.size(); ++k) {
    const auto& e = table->slots[k];
    const std::uint32_t bit = 1u << k;
    switch (e.role) {
      case Role::Display:
        for (std::size_t q = static_cast<std::size_t>(e.index) + 1;
             q < groups[static_cast<std::size_t>(e.group)].lit.size(); ++q)
          groups[static_cast<std::size_t>(e.group)].lit[q] |= bit;
        break;
      case Role::Embedded:
        groups[static_cast<std::size_t>(e.group)].embed.push_back(1u << e.index);
        coded.push_back({bit, e.index, false});
        break;
      case Role::Pattern:
        coded.push_back({bit, e.index, false});
        break;
      case Role::Complement:
        coded.push_back({bit, e.index, true});
        break;
      case Role::White:
        white |= bit;
        break;
      default:
        break;
    }
  }
  out.create(drive.size(), CV_32SC1);
  if (groups.size() == 1 &&
      packOneGroup(drive, codes, groups[0].r, groups[0].g, groups[0].b, *groups[0].level,
                   groups[0].lit, groups[0].embed, coded, white, out))
    return {};
  for (int y = 0; y < drive.rows; ++y) {
    const auto* d = drive.ptr<cv::Vec3b>(y);
    const auto* c = codes.empty() ? nullptr : codes.ptr<std::uint32_t>(y);
    auto* o = out.ptr<std::uint32_t>(y);
    for (int x = 0; x < drive.cols; ++x) {
      const std::uint32_t code = c ? c[x] : 0u;
      const std::size_t cell = static_cast<std::size_t>(((y & 7) << 3) | (x & 7));
      std::uint32_t w = white;
      for (const Group& G : groups) {
        const int sum = (G.r ? d[x][2] : 0) + (G.g ? d[x][1] : 0) + (G.b ? d[x][0] : 0);
        int q = (*G.level)[cell * kSums + static_cast<std::size_t>(sum)];
        for (std::uint32_t m : G.embed) q -= (code & m) ? 1 : 0;
        w |= G.lit[std::min(static_cast<std::size_t>(std::max(q, 0)), G.lit.size() - 1)];
      }
      for (const CodeSlot& s : coded)
        if ((((code >> s.index) & 1u) != 0) != s.inverted) w |= s.bit;
      o[x] = w;
    }
  }
  return {};
}

}  // namespace procam::unit
