#pragma once
// Binary-reflected Gray code (Gray, US patent 2,632,058, 1953): neighbouring values differ in one
// bit, so a pixel on a stripe boundary can only be decoded as one of the two stripes it straddles.
#include <bit>
#include <cstdint>

namespace procam::vision {

constexpr std::uint32_t toGray(std::uint32_t value) {
  return value ^ (value >> 1);
}

// Inverse of toGray for values of up to 16 bits (prefix XOR over the higher bits).
constexpr std::uint32_t fromGray(std::uint32_t gray) {
  gray ^= gray >> 1;
  gray ^= gray >> 2;
  gray ^= gray >> 4;
  gray ^= gray >> 8;
  return gray;
}

// Bits needed to give each of `count` values its own code (at least 1).
constexpr int bitsFor(std::uint32_t count) {
  return count <= 2 ? 1 : static_cast<int>(std::bit_width(count - 1));
}

// The Gray bit that flips between value `boundary - 1` and `boundary` (boundary > 0).
constexpr int grayEdgeBit(std::uint32_t boundary) {
  return std::countr_zero(boundary);
}

}  // namespace procam::vision
