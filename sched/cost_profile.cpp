#include "sched/cost_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace procam::sched {

CostProfile CostProfile::fromStats(const std::vector<TaskStats>& tasks) {
  CostProfile p;
  for (const TaskStats& t : tasks) {
    if (t.run_times.count() == 0) continue;
    Task task{t.name, {}};
    for (int i = 0; i < kPoints; ++i) task.us.push_back(t.run_times.percentileUs(i / 100.0));
    p.tasks_.push_back(std::move(task));
  }
  return p;
}

std::expected<CostProfile, std::string> CostProfile::parse(const std::string& text,
                                                           const std::string& name) {
  CostProfile p;
  std::istringstream lines(text);
  int line_no = 0;
  for (std::string line; std::getline(lines, line);) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string kind;
    if (!(words >> kind)) continue;
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (kind != "task")
      return std::unexpected(where + "'" + kind + "': expected 'task NAME' and " +
                             std::to_string(kPoints) + " run times in us");
    Task t;
    if (!(words >> t.name))
      return std::unexpected(where + "task: expected a task name after 'task'");
    for (const auto& other : p.tasks_)
      if (other.name == t.name)
        return std::unexpected(where + "task '" + t.name + "': expected each task once");
    for (std::string v; words >> v;) {
      char* end = nullptr;
      const double us = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !std::isfinite(us) || us < 0 ||
          (!t.us.empty() && us < t.us.back()))
        return std::unexpected(where + "task '" + t.name + "': value '" + v +
                               "': expected run times in us, non-negative and non-decreasing");
      t.us.push_back(us);
    }
    if (static_cast<int>(t.us.size()) != kPoints)
      return std::unexpected(where + "task '" + t.name + "': " + std::to_string(t.us.size()) +
                             " run times, expected " + std::to_string(kPoints) +
                             " (the percentiles 0 to 100)");
    p.tasks_.push_back(std::move(t));
  }
  return p;
}

std::string CostProfile::text() const {
  std::string out = "# procam cost profile: per task, run times in us at the percentiles 0..100\n";
  char number[32];
  for (const Task& t : tasks_) {
    out += "task " + t.name;
    for (double us : t.us) {
      std::snprintf(number, sizeof number, " %.3f", us);
      out += number;
    }
    out += "\n";
  }
  return out;
}

const std::vector<double>* CostProfile::task(const std::string& name) const {
  for (const Task& t : tasks_)
    if (t.name == name) return &t.us;
  return nullptr;
}

Nanos CostProfile::draw(const std::vector<double>& us, double u) {
  if (us.empty()) return Nanos(0);
  const double at = std::clamp(u, 0.0, 1.0) * static_cast<double>(us.size() - 1);
  const auto i = static_cast<std::size_t>(at);
  const double hi = i + 1 < us.size() ? us[i + 1] : us[i];
  const double v = us[i] + (hi - us[i]) * (at - static_cast<double>(i));
  return Nanos(static_cast<std::int64_t>(std::llround(v * 1000.0)));
}

}  // namespace procam::sched
