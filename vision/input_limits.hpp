#pragma once
// The bounds every input of procam is held to, in one place so docs/limits.md, the readers and
// the tests agree. Each is far above what a real unit produces (the margin is said beside it) and
// far below what would exhaust a controller's memory or stack: a file past its bound is refused
// with its size and the bound, never read until memory runs out.
#include <cstdint>

namespace procam::vision {

inline constexpr std::uintmax_t kKiB = 1024;
inline constexpr std::uintmax_t kMiB = 1024 * kKiB;
inline constexpr std::uintmax_t kGiB = 1024 * kMiB;

// Unit and installation descriptions: the largest shipped one is under 8 KiB.
inline constexpr std::uintmax_t kMaxDescriptionBytes = 1 * kMiB;
// Calibration files (every layout procam reads): a rig is about 2 KiB, a unit of eight devices
// about 12 KiB, the sample's XML 3 KiB.
inline constexpr std::uintmax_t kMaxCalibrationBytes = 4 * kMiB;
// Sequence layouts (sequence.yaml as procam patterns writes it): under 1 KiB.
inline constexpr std::uintmax_t kMaxLayoutBytes = 1 * kMiB;
// Small text files beside the data: tracker paths, cost profiles, latency histograms, OBJ
// material libraries.
inline constexpr std::uintmax_t kMaxSmallTextBytes = 16 * kMiB;
// PLY, OBJ and glTF meshes and point clouds, glTF buffers: a 12-megapixel scan's binary cloud is
// about 200 MiB, its ASCII form about 500 MiB.
inline constexpr std::uintmax_t kMaxMeshBytes = 1 * kGiB;
// Images: captures, float maps, textures. A 16-bit 100-megapixel TIFF is 200 MiB, a point map
// (3 float channels) of the most pixels below 1.5 GiB; OpenCV decodes at most 2 GiB from memory.
inline constexpr std::uintmax_t kMaxImageFileBytes = 1536 * kMiB;

// Nesting of YAML, JSON and XML files (maps in maps, lists in lists, tags in tags), checked
// before any library parses them: OpenCV's FileStorage parsers recurse once per level, and
// 100,000 levels overflow the stack. procam's own files nest at most 5 deep.
inline constexpr int kMaxNestingDepth = 64;

// Images and projector frames: either side (a 16-bit code at one pixel per stripe spans 65536)
// and in all (2^27 pixels holds a 100-megapixel sensor; an 8K projector is 2^25). The patterns of
// a projector are generated in memory together, about 45 frames of one byte a pixel.
inline constexpr int kMaxImageSide = 65536;
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 27;

}  // namespace procam::vision
