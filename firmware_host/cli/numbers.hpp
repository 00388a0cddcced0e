#pragma once
// Numbers typed on the command line, as value parsers for ArgParser::option: whole numbers and
// decimals within a range, and short comma-separated lists ("X,Y,Z"). The whole text must be the
// number ("12abc", "", " 5" and "+5" are refused), and every refusal reads
// "--opt 'text': expected <what>", with <what> given by the option or made from the range.
#include <array>
#include <charconv>
#include <concepts>
#include <cstddef>
#include <expected>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace procam::cli {

template <class T>
using ValueParser =
    std::function<std::expected<T, std::string>(const std::string& opt, const std::string& text)>;

// "--opt 'text': expected <expected>": the one shape of every refused value.
std::string badValue(const std::string& opt, const std::string& text, const std::string& expected);

enum class Radix { kDecimal, kDecimalOrHex };  // hex: "0x" then hex digits (V4L2 control ids)

// A whole number in [lo, hi]; <what> defaults to "a whole number from lo to hi".
template <std::integral T>
ValueParser<T> whole(T lo, T hi, std::string expected = {}, Radix radix = Radix::kDecimal) {
  if (expected.empty())
    expected = "a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
  return [lo, hi, expected, radix](const std::string& opt,
                                   const std::string& text) -> std::expected<T, std::string> {
    const char* first = text.data();
    const char* last = text.data() + text.size();
    int base = 10;
    if (radix == Radix::kDecimalOrHex && text.size() > 2 && text[0] == '0' &&
        (text[1] == 'x' || text[1] == 'X')) {
      first += 2;
      base = 16;
    }
    T v{};
    const auto [end, ec] = std::from_chars(first, last, v, base);
    if (text.empty() || ec != std::errc() || end != last || v < lo || v > hi)
      return std::unexpected(badValue(opt, text, expected));
    return v;
  };
}

// Which ends of a decimal range are allowed themselves.
enum class Ends { kClosed, kOpen };

// A finite decimal number in [lo, hi] (or (lo, hi) when open); <what> is the option's words,
// e.g. "degrees between 1 and 170".
ValueParser<double> decimal(double lo, double hi, std::string expected, Ends ends = Ends::kClosed);

// The finite decimal numbers of "a,b,c" (nullopt when a part is not one).
std::optional<std::vector<double>> decimalList(const std::string& text);

// Exactly N comma-separated finite numbers, e.g. numbers<3>("X,Y,Z (three numbers in mm)").
template <std::size_t N>
ValueParser<std::array<double, N>> numbers(std::string expected) {
  return [expected](const std::string& opt,
                    const std::string& text) -> std::expected<std::array<double, N>, std::string> {
    const auto parts = decimalList(text);
    if (!parts || parts->size() != N) return std::unexpected(badValue(opt, text, expected));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = (*parts)[i];
    return out;
  };
}

}  // namespace procam::cli
