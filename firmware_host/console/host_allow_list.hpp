#pragma once
// Which Host headers the console answers (issue 20). A page on another site can make a browser
// send requests to the console under a name the attacker's DNS points at 127.0.0.1 or the unit
// (DNS rebinding): the browser then lets that page read the answers, camera pictures included.
// The Host header still carries the attacker's name, so the console answers only the names it is
// reached by: its bound address, the names given to it (procamd --console-host NAME), localhost
// for a loopback bind, and, for a wildcard bind (0.0.0.0, ::), any IP address literal (the
// unit's addresses are not known in advance, and a literal cannot be rebound). The port must be
// the console's.
#include <string>
#include <vector>

namespace procam::console {

class HostAllowList {
 public:
  HostAllowList(const std::string& bind_host, int port, const std::vector<std::string>& names);
  bool allows(const std::string& host_header) const;
  // "127.0.0.1:8080, localhost:8080" for messages.
  std::string describe() const;

 private:
  std::vector<std::string> names_;  // lower case, IPv6 without brackets
  int port_;
  bool any_literal_;
};

// A name for --console-host: letters, digits, '-', '.' (a DNS name) or an IP literal.
bool validHostName(const std::string& name);

}  // namespace procam::console
