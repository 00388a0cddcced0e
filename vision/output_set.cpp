#include "vision/output_set.hpp"

#include <unistd.h>

#include <system_error>

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

// ".NAME.TAG-PID.EXT" beside `path`: hidden, apart from another process's, extension last.
fs::path besideWithTag(const fs::path& path, const char* tag) {
  std::string name = ".";
  name += path.stem().string();
  name += tag;
  name += std::to_string(static_cast<long>(::getpid()));
  name += path.extension().string();
  return path.parent_path() / name;
}

}  // namespace

OutputSet::~OutputSet() {
  removeStaged();
}

fs::path OutputSet::stage(const fs::path& target) {
  entries_.push_back({target, besideWithTag(target, ".staged-"), {}});
  return entries_.back().staged;
}

std::string OutputSet::inTargetsWords(std::string message) const {
  for (const Entry& e : entries_) {
    const std::string staged = e.staged.string(), target = e.target.string();
    for (auto at = message.find(staged); at != std::string::npos;
         at = message.find(staged, at + target.size()))
      message.replace(at, staged.size(), target);
  }
  return message;
}

void OutputSet::removeStaged() {
  std::error_code ignored;
  for (const Entry& e : entries_) {
    fs::remove(e.staged, ignored);
    if (!e.previous.empty()) fs::remove(e.previous, ignored);
  }
  entries_.clear();
}

std::expected<void, std::string> OutputSet::commit() {
  std::error_code ec;
  for (Entry& e : entries_) {
    if (!fs::exists(e.staged, ec))
      return std::unexpected(e.target.string() + ": was not written, expected every output");
    // A folder or device in the way is left for the rename to refuse, with the system's words.
    if (fs::is_regular_file(e.target, ec)) {
      e.previous = besideWithTag(e.target, ".previous-");
      fs::remove(e.previous, ec);
      fs::create_hard_link(e.target, e.previous, ec);
      if (ec) {
        const std::string why = ec.message();
        removeStaged();
        return std::unexpected(e.target.string() +
                               ": cannot keep the previous file while replacing it (" + why + ")");
      }
    }
  }
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    fs::rename(entries_[i].staged, entries_[i].target, ec);
    if (!ec) continue;
    const std::string why = entries_[i].target.string() + ": cannot rename into place (" +
                            ec.message() + "); no output was changed";
    std::error_code ignored;
    for (std::size_t j = 0; j < i; ++j) {
      const Entry& done = entries_[j];
      if (done.previous.empty())
        fs::remove(done.target, ignored);
      else
        fs::rename(done.previous, done.target, ignored);
    }
    removeStaged();
    return std::unexpected(why);
  }
  removeStaged();  // the staged names are gone; what is left are the previous files' links
  return {};
}

}  // namespace procam::vision
