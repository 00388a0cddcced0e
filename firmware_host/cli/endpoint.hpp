#pragma once
// HOST:PORT on the command line, one parser for every program and option that takes an address
// (procam status --connect, procam track-send --to, procamd --console and --tracker). The host
// is a name, an IPv4 address or a bracketed IPv6 address ("[::1]:8080"); whether it resolves is
// for the caller to find out, this only reads the text.
#include <expected>
#include <string>

#include "firmware_host/cli/numbers.hpp"

namespace procam::cli {

struct HostPort {
  std::string host;  // without an IPv6 address's brackets
  int port = 0;
  std::string text() const;  // "host:port", "[v6]:port"
};

// Port 0: a server may ask for it (the system picks a free port; tests use that), an address
// others send to may not.
enum class PortZero { kRefused, kAnyFree };

// "--opt 'text': expected HOST:PORT with a port from 1 to 65535, e.g. <example>" when malformed.
std::expected<HostPort, std::string> parseHostPort(const std::string& opt, const std::string& text,
                                                   PortZero zero, const std::string& example);

ValueParser<HostPort> hostPort(PortZero zero, std::string example);

}  // namespace procam::cli
