#include "firmware_host/cli/choices.hpp"

namespace procam::cli {

std::string wordList(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += i + 1 == words.size() ? " or " : ", ";
    out += words[i];
  }
  return out;
}

ValueParser<std::string> oneOf(std::vector<std::string> words) {
  std::vector<std::pair<std::string, std::string>> choices;
  for (const auto& w : words) choices.emplace_back(w, w);
  return oneOf<std::string>(std::move(choices));
}

}  // namespace procam::cli
