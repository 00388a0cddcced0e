#include "firmware_host/console/host_allow_list.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>

namespace procam::console {
namespace {

std::string lowerHostText(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ipLiteral(const std::string& s) {
  unsigned char buf[16];
  return inet_pton(AF_INET, s.c_str(), buf) == 1 || inet_pton(AF_INET6, s.c_str(), buf) == 1;
}

}  // namespace

bool validHostName(const std::string& name) {
  if (name.empty() || name.size() > 253) return false;
  if (ipLiteral(name)) return true;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '-' || c == '.'; });
}

HostAllowList::HostAllowList(const std::string& bind_host, int port,
                             const std::vector<std::string>& names)
    : port_(port) {
  const std::string bound = lowerHostText(bind_host);
  any_literal_ = bound == "0.0.0.0" || bound == "::" || bound.empty();
  if (!any_literal_) names_.push_back(bound);
  if (bound == "localhost" || bound == "::1" || bound.starts_with("127.")) {
    names_.push_back("localhost");
    names_.push_back(bound.starts_with("127.") ? "127.0.0.1" : "::1");
  }
  for (const auto& n : names) names_.push_back(lowerHostText(n));
  std::sort(names_.begin(), names_.end());
  names_.erase(std::unique(names_.begin(), names_.end()), names_.end());
}

bool HostAllowList::allows(const std::string& header) const {
  const std::string h = lowerHostText(header);
  std::string host, port_text;
  if (h.starts_with('[')) {  // [v6]:port
    const auto close = h.find(']');
    if (close == std::string::npos) return false;
    host = h.substr(1, close - 1);
    if (close + 1 < h.size()) {
      if (h[close + 1] != ':') return false;
      port_text = h.substr(close + 2);
    }
  } else {
    const auto colon = h.find(':');
    host = h.substr(0, colon);
    if (colon != std::string::npos) port_text = h.substr(colon + 1);
  }
  int port = 80;  // a Host without a port names the scheme's default
  if (!port_text.empty() || h.ends_with(':')) {
    if (port_text.empty() || port_text.size() > 5 ||
        !std::all_of(port_text.begin(), port_text.end(),
                     [](char c) { return c >= '0' && c <= '9'; }))
      return false;
    port = std::stoi(port_text);
  }
  if (port != port_) return false;
  if (any_literal_ && ipLiteral(host)) return true;
  return std::binary_search(names_.begin(), names_.end(), host);
}

std::string HostAllowList::describe() const {
  std::string out;
  for (const auto& n : names_)
    out += (out.empty() ? "" : ", ") + (n.find(':') != std::string::npos ? "[" + n + "]" : n) +
           ":" + std::to_string(port_);
  if (any_literal_)
    out += std::string(out.empty() ? "" : ", ") + "any IP address:" + std::to_string(port_);
  return out;
}

}  // namespace procam::console
