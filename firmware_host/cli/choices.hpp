#pragma once
// Options that take one word of a fixed set ("--decision auto|complement|threshold|both"), as
// value parsers for ArgParser::option. A refusal lists the words: "--opt 'text': expected a, b
// or c".
#include <string>
#include <utility>
#include <vector>

#include "firmware_host/cli/numbers.hpp"

namespace procam::cli {

// "a", "a or b", "a, b or c".
std::string wordList(const std::vector<std::string>& words);

// One of the words, read as the value paired with it.
template <class T>
ValueParser<T> oneOf(std::vector<std::pair<std::string, T>> choices) {
  std::vector<std::string> words;
  for (const auto& c : choices) words.push_back(c.first);
  return [choices = std::move(choices), expected = wordList(words)](
             const std::string& opt, const std::string& text) -> std::expected<T, std::string> {
    for (const auto& [word, value] : choices)
      if (word == text) return value;
    return std::unexpected(badValue(opt, text, expected));
  };
}

// One of the words, kept as the word.
ValueParser<std::string> oneOf(std::vector<std::string> words);

}  // namespace procam::cli
