#pragma once
// A small command-line parser shared by every procam program: declared options, --help generated
// from the declarations, and one clear message (exit code 2) for anything it does not understand.
#include <optional>
#include <string>
#include <vector>

namespace procam::cli {

// Exit codes shared by all programs.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure =
    1;  // the job ran and found problems (violations, failed checks)
inline constexpr int kExitBadInput = 2;  // usage errors and malformed input files

class ArgParser {
 public:
  ArgParser(std::string program, std::string summary);

  // An option taking a value ("--unit FILE"). Required options are checked by parse().
  ArgParser& option(std::string name, std::string metavar, std::string help, bool required = false,
                    std::optional<std::string> default_value = std::nullopt);
  // A boolean switch ("--fifo").
  ArgParser& flag(std::string name, std::string help);
  // Trailing positional arguments are refused unless allowed.
  ArgParser& positional(std::string metavar, std::string help);

  // Returns an exit code when the program should stop now (--help printed: 0; error printed: 2),
  // or nullopt when the arguments were understood.
  std::optional<int> parse(int argc, char** argv);

  bool has(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;
  std::string getOr(const std::string& name, const std::string& fallback) const;
  const std::vector<std::string>& positionals() const { return positional_values_; }
  std::string usage() const;
  const std::string& program() const { return program_; }

 private:
  struct Spec {
    std::string name, metavar, help;
    bool takes_value = false;
    bool required = false;
    std::optional<std::string> default_value;
    std::optional<std::string> value;
    bool seen = false;
  };
  Spec* find(const std::string& name);
  const Spec* find(const std::string& name) const;

  std::string program_, summary_;
  std::vector<Spec> specs_;
  std::string positional_metavar_, positional_help_;
  std::vector<std::string> positional_values_;
};

}  // namespace procam::cli
