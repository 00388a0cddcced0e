#include "firmware_host/display/display_packing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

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

int channelCount(std::uint8_t leds) {
  return int((leds & sched::kLedRed) != 0) + int((leds & sched::kLedGreen) != 0) +
         int((leds & sched::kLedBlue) != 0);
}

// An LED group's levels for one dither phase. `level` is the truth (filled by quantizeLevel);
// `slope` and `offset` restate it as trunc(fma(sum, slope, offset[cell])) in floats, which a
// SIMD kernel evaluates for 8 pixels at once where the table would need a gather per pixel.
struct LevelTable {
  std::vector<std::uint8_t> level;  // [cell * kSums + sum], cell = (y & 7) * 8 + (x & 7)
  float slope = 0;
  std::array<float, 64> offset{};
  bool affine = false;  // the float form gives `level` exactly at every sum the group can reach
};

// quantizeLevel is e + floor(sum (n - e) / (255 c) + t) for a threshold t per cell: the offset
// of each cell is taken from the table (the middle of the interval of offsets that give its
// levels with that slope), and the float form is then checked against every reachable sum, so
// the kernel that uses it is exact or is not used.
void fitAffine(LevelTable& t, const render::PackedSlotTable::Group& g) {
  const int c = channelCount(g.leds);
  const int reach = 255 * c;
  const double slope = c ? double(g.display - g.embedded) / reach : 0.0;
  t.slope = static_cast<float>(slope);
  for (int cell = 0; cell < 64; ++cell) {
    const std::uint8_t* row = t.level.data() + static_cast<std::size_t>(cell * kSums);
    double lo = -1e9, hi = 1e9;
    for (int s = 0; s <= reach; ++s) {
      lo = std::max(lo, row[s] - s * slope);
      hi = std::min(hi, row[s] + 1 - s * slope);
    }
    if (!(lo < hi)) return;
    t.offset[static_cast<std::size_t>(cell)] = static_cast<float>((lo + hi) / 2);
    for (int s = 0; s <= reach; ++s)
      if (static_cast<int>(std::fma(static_cast<float>(s), t.slope,
                                    t.offset[static_cast<std::size_t>(cell)])) != row[s])
        return;
  }
  t.affine = true;
}

// The dither repeats every 64 frames (bitplane_packer.hpp: the threshold index advances by 37
// mod 64 a frame), so a table serves every frame of its phase; they are kept per thread (the
// packer's callers each run on one) for the group's LEDs, n and e.
const LevelTable& levelTable(const render::PackedSlotTable::Group& g, std::int64_t frame) {
  thread_local std::unordered_map<std::uint64_t, LevelTable> tables;
  const std::uint64_t key = (static_cast<std::uint64_t>(g.leds) << 48) |
                            (static_cast<std::uint64_t>(g.display & 0xffff) << 32) |
                            (static_cast<std::uint64_t>(g.embedded & 0xffff) << 16) |
                            static_cast<std::uint64_t>(frame & 63);
  auto [it, fresh] = tables.try_emplace(key);
  if (fresh) {
    LevelTable& t = it->second;
    t.level.resize(64 * kSums);
    for (int cell = 0; cell < 64; ++cell)
      for (int sum = 0; sum < kSums; ++sum)
        t.level[static_cast<std::size_t>(cell * kSums + sum)] = static_cast<std::uint8_t>(
            render::quantizeLevel(rgbWithSum(sum, g.leds), cell & 7, cell >> 3, frame, g));
    fitAffine(t, g);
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

// One LED group's frame, reduced to what a pixel needs.
struct OneGroup {
  bool r = false, g = false, b = false;
  const LevelTable* level = nullptr;
  const std::vector<std::uint32_t>* lit = nullptr;  // [q]: the display slots with index < q
  std::uint32_t white = 0;
  CodeTables t;
};

// The pixels [x0, x1) of row y by table look-ups: any CPU, any frame the tables take.
void packRowPortable(const OneGroup& p, const cv::Mat& drive, const cv::Mat& codes, int y, int x0,
                     int x1, cv::Mat& out) {
  const auto* d = drive.ptr<cv::Vec3b>(y);
  const auto* c = codes.empty() ? nullptr : codes.ptr<std::uint32_t>(y);
  auto* o = out.ptr<std::uint32_t>(y);
  const std::uint8_t* row_level =
      p.level->level.data() + static_cast<std::size_t>((y & 7) << 3) * kSums;
  const std::vector<std::uint32_t>& lit = *p.lit;
  const int top = static_cast<int>(lit.size()) - 1;
  for (int x = x0; x < x1; ++x) {
    const std::uint32_t v = c ? p.t.compact(c[x]) : 0u;
    const int sum = (p.r ? d[x][2] : 0) + (p.g ? d[x][1] : 0) + (p.b ? d[x][0] : 0);
    const int taken = p.t.embedded[v];
    const int q =
        row_level[static_cast<std::size_t>(x & 7) * kSums + static_cast<std::size_t>(sum)] - taken;
    o[x] = p.white | p.t.word[v] | lit[static_cast<std::size_t>(std::clamp(q, 0, top))];
  }
}

#if defined(__x86_64__)
bool cpuHasAvx2() {
  static const bool ok = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return ok;
}

// 8 pixels a step in 32-bit lanes, no gathers (slow on the AMD hosts): the drive's BGR bytes
// are shuffled into one pixel a lane and summed by multiply-adds, the level is the float form
// of the table (LevelTable::affine), the lit word a 32-entry table read by four in-register
// permutes (vpermd, 8 entries each) and blends on bits 3 and 4 of the level, and each code
// bit the frame looks at flips its slots' bits and takes its embedded plane by a compare mask.
// The row's last width % 8 pixels go through the portable loop.
__attribute__((target("avx2,fma"))) void packOneGroupAvx2(const OneGroup& p, const cv::Mat& drive,
                                                          const cv::Mat& codes, cv::Mat& out) {
  // Lane 0 takes the 16 bytes from pixel 0 (pixels 0-3 at byte 3j), lane 1 those from byte 8
  // (pixels 4-7 at byte 4 + 3j), so no load reads past the 8 pixels' 24 bytes.
  alignas(32) std::array<std::int8_t, 32> pick{};
  for (int lane = 0; lane < 2; ++lane)
    for (int j = 0; j < 4; ++j) {
      const int first = lane ? 4 + 3 * j : 3 * j;
      std::int8_t* dst = pick.data() + lane * 16 + j * 4;
      dst[0] = p.b ? static_cast<std::int8_t>(first) : -1;  // -1: shuffled in as 0
      dst[1] = p.g ? static_cast<std::int8_t>(first + 1) : -1;
      dst[2] = p.r ? static_cast<std::int8_t>(first + 2) : -1;
      dst[3] = -1;
    }
  const __m256i shuffle = _mm256_load_si256(reinterpret_cast<const __m256i*>(pick.data()));
  const __m256i ones8 = _mm256_set1_epi8(1), ones16 = _mm256_set1_epi16(1);

  alignas(32) std::array<std::uint32_t, 32> lit{};
  for (std::size_t q = 0; q < lit.size(); ++q) lit[q] = (*p.lit)[std::min(q, p.lit->size() - 1)];
  __m256i lit8[4];  // plain arrays: GCC drops a vector type's attributes in std::array
  for (std::size_t k = 0; k < 4; ++k)
    lit8[k] = _mm256_load_si256(reinterpret_cast<const __m256i*>(lit.data() + 8 * k));

  // Code bit i: a word with it set differs from one without in diff[i] (the slots that show it
  // or its complement), and takes `taken[i]` of the group's planes.
  const int bits = codes.empty() ? 0 : p.t.bits;
  __m256i mask[kMaxCodeBits], diff[kMaxCodeBits], taken[kMaxCodeBits];
  for (int i = 0; i < bits; ++i) {
    const auto u = static_cast<std::size_t>(i), one = std::size_t{1} << i;
    mask[u] = _mm256_set1_epi32(static_cast<int>(1u << p.t.index[u]));
    diff[u] = _mm256_set1_epi32(static_cast<int>(p.t.word[one] ^ p.t.word[0]));
    taken[u] = _mm256_set1_epi32(p.t.embedded[one]);
  }
  const bool any_taken = p.t.embedded.back() != 0;
  const __m256i base = _mm256_set1_epi32(static_cast<int>(p.white | p.t.word[0]));
  const __m256 slope = _mm256_set1_ps(p.level->slope);
  const __m256i zero = _mm256_setzero_si256();

  const int wide = drive.cols - drive.cols % 8;
  for (int y = 0; y < drive.rows; ++y) {
    const std::uint8_t* d = drive.ptr<std::uint8_t>(y);
    const auto* c = codes.empty() ? nullptr : codes.ptr<std::uint32_t>(y);
    auto* o = out.ptr<std::uint32_t>(y);
    const __m256 offset = _mm256_loadu_ps(p.level->offset.data() + (y & 7) * 8);
    for (int x = 0; x < wide; x += 8) {
      const std::uint8_t* px = d + 3 * x;
      const __m256i bgr = _mm256_inserti128_si256(
          _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(px))),
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(px + 8)), 1);
      const __m256i sum =
          _mm256_madd_epi16(_mm256_maddubs_epi16(_mm256_shuffle_epi8(bgr, shuffle), ones8), ones16);
      __m256i q = _mm256_cvttps_epi32(_mm256_fmadd_ps(_mm256_cvtepi32_ps(sum), slope, offset));
      __m256i w = base;
      if (bits) {
        const __m256i code = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + x));
        for (std::size_t i = 0; i < static_cast<std::size_t>(bits); ++i) {
          const __m256i set = _mm256_cmpeq_epi32(_mm256_and_si256(code, mask[i]), mask[i]);
          w = _mm256_xor_si256(w, _mm256_and_si256(set, diff[i]));
          q = _mm256_sub_epi32(q, _mm256_and_si256(set, taken[i]));
        }
        if (any_taken) q = _mm256_max_epi32(q, zero);
      }
      const __m256 bit3 = _mm256_castsi256_ps(_mm256_slli_epi32(q, 28));
      const __m256 bit4 = _mm256_castsi256_ps(_mm256_slli_epi32(q, 27));
      __m256 by_low[4];  // lit8[k][q & 7]
      for (std::size_t k = 0; k < 4; ++k)
        by_low[k] = _mm256_castsi256_ps(_mm256_permutevar8x32_epi32(lit8[k], q));
      const __m256 lo = _mm256_blendv_ps(by_low[0], by_low[1], bit3);
      const __m256 hi = _mm256_blendv_ps(by_low[2], by_low[3], bit3);
      w = _mm256_or_si256(w, _mm256_castps_si256(_mm256_blendv_ps(lo, hi, bit4)));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + x), w);
    }
    packRowPortable(p, drive, codes, y, wide, drive.cols, out);
  }
}
#endif

bool avx2Ready(const OneGroup& p) {
#if defined(__x86_64__)
  return cpuHasAvx2() && p.level->affine;
#else
  (void)p;
  return false;
#endif
}

// Every frame's packing of one LED group (the plans' usual case), by tables over the code bits
// and `kernel`: the same words as the general loop below, for a fraction of its time. False
// (nothing written) when the frame's slots look at more code bits than the tables take.
template <typename CodeSlot>
std::expected<bool, std::string> packOneGroup(const cv::Mat& drive, const cv::Mat& codes,
                                              OneGroup p, const std::vector<std::uint32_t>& embed,
                                              const std::vector<CodeSlot>& coded, PackKernel kernel,
                                              cv::Mat& out) {
  CodeTables& t = p.t;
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
  const bool avx2 = kernel != PackKernel::kPortable && avx2Ready(p);
  if (kernel == PackKernel::kAvx2 && !avx2)
    return std::unexpected(std::string("pack: the AVX2 kernel was asked for, but ") +
                           (packAvx2Available() ? "the frame's levels have no exact float form"
                                                : "the CPU lacks AVX2 or FMA"));
#if defined(__x86_64__)
  if (avx2) {
    packOneGroupAvx2(p, drive, codes, out);
    return true;
  }
#endif
  for (int y = 0; y < drive.rows; ++y) packRowPortable(p, drive, codes, y, 0, drive.cols, out);
  return true;
}

}  // namespace

bool packAvx2Available() {
#if defined(__x86_64__)
  return cpuHasAvx2();
#else
  return false;
#endif
}

std::expected<cv::Mat, std::string> packDriveWords(const cv::Mat& drive,
                                                   const std::vector<sched::Slot>& slots,
                                                   std::int64_t frame, const cv::Mat& codes,
                                                   PackKernel kernel) {
  cv::Mat out;
  if (auto r = packDriveWordsInto(drive, slots, frame, codes, out, kernel); !r)
    return std::unexpected(r.error());
  return out;
}

std::expected<void, std::string> packDriveWordsInto(const cv::Mat& drive,
                                                    const std::vector<sched::Slot>& slots,
                                                    std::int64_t frame, const cv::Mat& codes,
                                                    cv::Mat& out, PackKernel kernel) {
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
    const LevelTable* level = nullptr;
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
  if (groups.size() == 1) {
    OneGroup p;
    p.r = groups[0].r, p.g = groups[0].g, p.b = groups[0].b;
    p.level = groups[0].level;
    p.lit = &groups[0].lit;
    p.white = white;
    auto done = packOneGroup(drive, codes, p, groups[0].embed, coded, kernel, out);
    if (!done) return std::unexpected(done.error());
    if (*done) return {};
  }
  if (kernel == PackKernel::kAvx2)
    return std::unexpected("pack: the AVX2 kernel takes one LED group and at most " +
                           std::to_string(kMaxCodeBits) + " code bits");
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
        int q = G.level->level[cell * kSums + static_cast<std::size_t>(sum)];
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
