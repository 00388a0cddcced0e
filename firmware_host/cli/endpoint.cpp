#include "firmware_host/cli/endpoint.hpp"

namespace procam::cli {

std::string HostPort::text() const {
  const std::string shown = host.find(':') == std::string::npos ? host : "[" + host + "]";
  return shown + ":" + std::to_string(port);
}

std::expected<HostPort, std::string> parseHostPort(const std::string& opt, const std::string& text,
                                                   PortZero zero, const std::string& example) {
  const int lowest = zero == PortZero::kAnyFree ? 0 : 1;
  const auto bad = [&] {
    return std::unexpected(
        badValue(opt, text,
                 "HOST:PORT with a port from " +
                     std::string(zero == PortZero::kAnyFree ? "0 (any free port)" : "1") +
                     " to 65535, e.g. " + example));
  };
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) return bad();
  HostPort hp;
  hp.host = text.substr(0, colon);
  if (hp.host.size() > 2 && hp.host.front() == '[' && hp.host.back() == ']')
    hp.host = hp.host.substr(1, hp.host.size() - 2);
  else if (hp.host.find_first_of(":[]") != std::string::npos)
    return bad();  // an IPv6 address needs its brackets, or its last group reads as the port
  const auto port = whole<int>(lowest, 65535)(opt, text.substr(colon + 1));
  if (hp.host.empty() || !port) return bad();
  hp.port = *port;
  return hp;
}

ValueParser<HostPort> hostPort(PortZero zero, std::string example) {
  return [zero, example](const std::string& opt, const std::string& text) {
    return parseHostPort(opt, text, zero, example);
  };
}

}  // namespace procam::cli
