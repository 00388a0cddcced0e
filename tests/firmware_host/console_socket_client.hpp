#pragma once
// Raw sockets for the console's hardening tests: connections from a chosen loopback address
// (Linux answers all of 127/8), bytes sent as they are, and answers read back with a receive
// timeout that only guards against a hang.
#include <string>

namespace procam::console::wire {

// A connection to 127.0.0.1:port from `from` (e.g. "127.0.3.7"); -1 when it fails.
int connectFrom(int port, const std::string& from = "127.0.0.1", int guard_ms = 5000);
bool sendAll(int fd, const std::string& bytes);

struct RawAnswer {
  int status = 0;  // 0: the connection closed (or the guard ran out) before an answer
  std::string head, body;
  bool closed_after = false;  // the server closed the connection after this answer
};
// Reads one answer (head and Content-Length body); with `wait_close`, then whether the server
// closes the connection.
RawAnswer readAnswer(int fd, bool wait_close = false);
// Everything until the server closes the connection (or the guard runs out).
std::string readAll(int fd);
// Whether the server closed the connection (a read returns end of file before the guard).
bool closedByServer(int fd);
// One request on a new connection from `from`; the answer.
RawAnswer request(int port, const std::string& bytes, const std::string& from = "127.0.0.1",
                  bool wait_close = false);
// "GET path HTTP/1.1" with the console's own Host.
std::string getRequest(int port, const std::string& path, const std::string& extra = "");

}  // namespace procam::console::wire
