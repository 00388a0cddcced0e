#pragma once
// One HTTP/1.x request read from a connection's bytes as they come, strictly (issue 20): the
// console answers browsers, curl and procam status, none of which needs the lenient corners of
// HTTP, and each leniency is a way to make the console and something in front of it disagree on
// where a request ends. Refused: a second Content-Length (even an equal one), any
// Transfer-Encoding (501: only Content-Length bodies), a body on GET or HEAD, bare LF line ends,
// folded header lines, a space before a header's colon, control characters, a request line or
// head over its limit. The parser never blocks and never reads past the request's own bytes: the
// next pipelined request stays in its buffer.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace procam::console {

struct HttpRequest {
  std::string method;   // "GET", "POST", ...
  std::string target;   // as sent: "/api/image/capture/0?x=1"
  std::string path;     // the target before '?', percent-decoded
  std::string version;  // "HTTP/1.1" or "HTTP/1.0"
  std::vector<std::pair<std::string, std::string>> headers;  // names lower-case, in order
  std::multimap<std::string, std::string> params;            // the query, percent-decoded
  std::string body;
  std::string remote_addr;           // filled in by the server
  std::vector<std::string> matches;  // the route's regex groups, filled in by the router

  // The header's value, or "" when absent (the parser refuses duplicates of the ones it reads).
  std::string header(std::string_view lower_name) const;
  bool hasHeader(std::string_view lower_name) const;
  std::string param(const std::string& name) const;
  bool hasParam(const std::string& name) const { return params.contains(name); }
  // Whether the connection may carry another request after this one.
  bool keepAlive() const;
};

struct HttpLimits {
  std::size_t max_target = 2048;  // 414 beyond
  std::size_t max_head = 8192;    // request line and headers together; 431 beyond
  std::size_t max_headers = 64;   // 431 beyond
  std::size_t max_body = 4096;    // 413 beyond
};

class HttpRequestParser {
 public:
  enum class State { kNeedMore, kComplete, kError };
  struct Error {
    int status = 400;
    std::string message;
  };

  explicit HttpRequestParser(HttpLimits limits = {}) : limits_(limits) {}

  // Appends bytes from the connection and parses as far as they go.
  State feed(std::string_view bytes);
  // Parses what is buffered (after take(), the next pipelined request may already be there).
  State parse();
  // The complete request; the parser starts on the next one.
  HttpRequest take();
  const Error& error() const { return error_; }
  // Whether any byte of a request has arrived (a connection between requests has none).
  bool started() const { return !buffer_.empty() || head_done_; }

 private:
  State fail(int status, std::string message);
  State parseHead(std::size_t head_end);

  HttpLimits limits_;
  std::string buffer_;
  HttpRequest request_;
  bool head_done_ = false;
  std::size_t body_length_ = 0;
  State state_ = State::kNeedMore;
  Error error_;
};

// "%41b+c" -> "Ab c" (plus as space only in a query); nullopt for a malformed escape or a
// decoded control character.
std::optional<std::string> percentDecode(std::string_view text, bool plus_is_space);

}  // namespace procam::console
