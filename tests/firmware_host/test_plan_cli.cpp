// `procam plan` as a user runs it: the table, summary and verdict for a good unit (exit 0), one
// clear message for a bad file (exit 2), every violation for a unit that breaks I4 and I7
// (exit 1).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/test_paths.hpp"

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Outcome procam(const std::vector<std::string>& args) {
  std::string cmd = quoted(PROCAM_BINARY);
  for (const auto& a : args) cmd += " " + quoted(a);
  cmd += " 2>&1";
  Outcome r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string repo(const std::string& rel) {
  return (procam::test::sourceDir() / rel).string();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

int countPrefix(const std::vector<std::string>& ls, const std::string& prefix) {
  return static_cast<int>(
      std::count_if(ls.begin(), ls.end(), [&](auto& l) { return l.rfind(prefix, 0) == 0; }));
}

TEST(ProcamPlan, GoodUnitPrintsTableSummaryAndExitsZero) {
  const Outcome r = procam({"plan", "--unit", repo("hw/units/lc4500.yaml")});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const auto ls = lines(r.out);
  ASSERT_FALSE(ls.empty());
  EXPECT_EQ(ls[0].rfind("plan 'hidden': 12 frames a cycle, 24 slots a frame", 0), 0u) << ls[0];
  // 12 frames: one projector row and one trigger row each.
  EXPECT_EQ(countPrefix(ls, "       trigger"), 12) << r.out;
  EXPECT_NE(r.out.find("W  B  D  D"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("P9 C9 D"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("legend: D display plane"), std::string::npos);
  EXPECT_NE(r.out.find("summary: display light 91.7%, pattern slots 100.0/s, captures/s cam0 "
                       "60.0, code sets/s 5.00"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(ls.back(), "plan valid: no violation of I1-I7");
}

TEST(ProcamPlan, KindOptionChoosesThePlan) {
  Outcome r = procam({"plan", "--unit", repo("hw/units/office1998.yaml"), "--kind", "display"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("plan 'display': 1 frames a cycle", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("display light 100.0%"), std::string::npos);
  r = procam({"plan", "--unit", repo("hw/units/lc4500.yaml"), "--kind", "sideways"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("expected one of display, hidden, fast, calibration"), std::string::npos);
}

TEST(ProcamPlan, HelpAndUsage) {
  Outcome r = procam({"plan", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--unit FILE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--kind KIND"), std::string::npos) << r.out;
  r = procam({"plan"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("missing required option --unit"), std::string::npos) << r.out;
}

TEST(ProcamPlan, EveryBadUnitFileExitsTwoNamingTheFile) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(repo("tests/hw/bad_units"))) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    const Outcome r = procam({"plan", "--unit", e.path().string()});
    EXPECT_EQ(r.exit_code, 2) << e.path() << "\n" << r.out;
    for (const auto& l : lines(r.out)) {
      EXPECT_EQ(l.rfind(e.path().string() + ":", 0), 0u) << l;
      EXPECT_NE(l.find("expected"), std::string::npos) << l;
    }
  }
  EXPECT_GE(files, 15);
  const Outcome r = procam({"plan", "--unit", repo("tests/hw/bad_units/no_such_file.yaml")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("cannot read"), std::string::npos) << r.out;
}

TEST(ProcamPlan, ViolatingUnitExitsOneListingEveryViolation) {
  const Outcome r =
      procam({"plan", "--unit", repo("tests/firmware_host/plan_cli_units/violates_i4_i7.yaml")});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const auto ls = lines(r.out);
  // The table still comes first, then the summary.
  EXPECT_EQ(ls.front().rfind("plan 'hidden': 6 frames a cycle", 0), 0u) << r.out;
  EXPECT_EQ(countPrefix(ls, "summary: "), 1);
  // I4 in each of the 6 frames (2 references + 4 patterns), I7 twice: all 8 listed.
  EXPECT_EQ(countPrefix(ls, "  I4: "), 6) << r.out;
  EXPECT_EQ(countPrefix(ls, "  I7: "), 2) << r.out;
  for (int f = 0; f < 6; ++f)
    EXPECT_EQ(countPrefix(ls, "  I4: frame " + std::to_string(f) + " slot "), 1) << f << r.out;
  EXPECT_EQ(countPrefix(ls, "8 violation(s):"), 1) << r.out;
  EXPECT_NE(r.out.find("= 715.000 us exceeds the slot 694.444 us"), std::string::npos);
  EXPECT_NE(r.out.find("worker task budgets add up to 18000.0 us"), std::string::npos);
  EXPECT_NE(r.out.find("real-time task 'present' budget 200.000 us"), std::string::npos);
}

TEST(ProcamPlan, ShippedUnitsAreValid) {
  for (const char* unit : {"lc4500", "office1998", "default"}) {
    const Outcome r = procam({"plan", "--unit", repo(std::string("hw/units/") + unit + ".yaml")});
    EXPECT_EQ(r.exit_code, 0) << unit << "\n" << r.out;
  }
}

}  // namespace
