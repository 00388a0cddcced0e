#pragma once
// Lengths typed by people: "1mm", "0.5 mm", "2cm", "0.001m", "40um", or a bare number (mm).
#include <expected>
#include <string>
#include <string_view>

namespace procam::vision {

// Millimetres; refuses empty text, unknown units, and values that are not finite and positive.
std::expected<double, std::string> parseLengthMm(std::string_view text);

}  // namespace procam::vision
