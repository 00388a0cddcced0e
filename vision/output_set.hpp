#pragma once
// A command's outputs appear together or not at all. atomic_file.hpp makes each file whole; a
// command that writes a cloud, a depth map and a picture must also not leave the cloud behind
// when the picture fails (`procam scan` did, with exit 1). Each output is written to a hidden
// file beside its target (so the renames stay on one file system); commit() renames them all
// into place, and a set that is not committed removes what it wrote.
#include <expected>
#include <filesystem>
#include <string>
#include <vector>

namespace procam::vision {

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();

  // Where to write `target` for now: beside it, hidden, with its extension (writers choose the
  // format from it).
  std::filesystem::path stage(const std::filesystem::path& target);

  // Every staged file onto its target. Targets that existed are kept as hard links until the
  // end, so when a rename fails the ones already replaced get their old contents back and new
  // ones are removed: the folder is as it was, and the message says which rename failed.
  std::expected<void, std::string> commit();

  // A writer's message about a staged file, with the staged names replaced by their targets'
  // (the user named "cloud.ply", not ".cloud.staged-4242.ply").
  std::string inTargetsWords(std::string message) const;

 private:
  struct Entry {
    std::filesystem::path target, staged, previous;
  };
  void removeStaged();
  std::vector<Entry> entries_;
};

}  // namespace procam::vision
