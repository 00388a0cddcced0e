#include "firmware_host/console/http_request_parser.hpp"

#include <algorithm>
#include <cctype>

namespace procam::console {
namespace {

// RFC 9110 token characters (method and header names).
bool isTokenChar(unsigned char c) {
  return std::isalnum(c) ||
         std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) != std::string_view::npos;
}

bool isToken(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return isTokenChar(c); });
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Methods whose requests carry no body here: a body on them is refused, not skipped, so nothing
// in front of the console can read it as a second request.
bool bodyless(std::string_view method) {
  return method == "GET" || method == "HEAD" || method == "DELETE" || method == "OPTIONS";
}

}  // namespace

std::optional<std::string> percentDecode(std::string_view text, bool plus_is_space) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hexValue(text[i + 1]), lo = hexValue(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+' && plus_is_space) {
      c = ' ';
    }
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return std::nullopt;
    out.push_back(c);
  }
  return out;
}

std::string HttpRequest::header(std::string_view name) const {
  for (const auto& [k, v] : headers)
    if (k == name) return v;
  return {};
}

bool HttpRequest::hasHeader(std::string_view name) const {
  return std::any_of(headers.begin(), headers.end(),
                     [&](const auto& h) { return h.first == name; });
}

std::string HttpRequest::param(const std::string& name) const {
  auto it = params.find(name);
  return it == params.end() ? std::string() : it->second;
}

bool HttpRequest::keepAlive() const {
  const std::string c = lower(header("connection"));
  if (c.find("close") != std::string::npos) return false;
  if (version == "HTTP/1.0") return c.find("keep-alive") != std::string::npos;
  return true;
}

HttpRequestParser::State HttpRequestParser::fail(int status, std::string message) {
  error_ = {status, std::move(message)};
  return state_ = State::kError;
}

HttpRequestParser::State HttpRequestParser::feed(std::string_view bytes) {
  if (state_ == State::kError) return state_;
  buffer_.append(bytes);
  return parse();
}

HttpRequestParser::State HttpRequestParser::parse() {
  if (state_ != State::kNeedMore) return state_;
  if (!head_done_) {
    // A bare LF is refused wherever it appears in the head, so "\n\n" cannot end a head that
    // something else would end at "\r\n\r\n".
    const std::size_t end = buffer_.find("\r\n\r\n");
    const std::size_t scan =
        std::min(end == std::string::npos ? buffer_.size() : end + 4, buffer_.size());
    for (std::size_t i = 0; i < scan; ++i)
      if (buffer_[i] == '\n' && (i == 0 || buffer_[i - 1] != '\r'))
        return fail(400, "bad request: a line ends in a bare LF (expected CRLF)");
    if (end == std::string::npos) {
      const std::size_t line_end = buffer_.find("\r\n");
      if (line_end == std::string::npos && buffer_.size() > limits_.max_target + 32)
        return fail(414, "request URI too long");
      if (buffer_.size() > limits_.max_head) return fail(431, "request header fields too large");
      return State::kNeedMore;
    }
    if (end + 4 > limits_.max_head) return fail(431, "request header fields too large");
    if (parseHead(end) == State::kError) return state_;
    buffer_.erase(0, end + 4);
    head_done_ = true;
  }
  if (buffer_.size() < body_length_) return State::kNeedMore;
  request_.body = buffer_.substr(0, body_length_);
  buffer_.erase(0, body_length_);
  return state_ = State::kComplete;
}

HttpRequestParser::State HttpRequestParser::parseHead(std::size_t head_end) {
  const std::string_view head(buffer_.data(), head_end);
  const std::size_t line_end = std::min(head.find("\r\n"), head.size());
  const std::string_view line = head.substr(0, line_end);
  // METHOD SP target SP HTTP/1.x, single spaces.
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos)
    return fail(400, "bad request line: expected 'METHOD /path HTTP/1.1'");
  const std::string_view method = line.substr(0, sp1);
  const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (!isToken(method)) return fail(400, "bad request line: the method is not a token");
  if (target.size() > limits_.max_target) return fail(414, "request URI too long");
  if (target.empty() || target.front() != '/')
    return fail(400, "bad request target: expected a path starting with '/'");
  for (unsigned char c : target)
    if (c <= 0x20 || c >= 0x7f) return fail(400, "bad request target: a control or non-ASCII byte");
  if (version != "HTTP/1.1" && version != "HTTP/1.0")
    return fail(505, "HTTP version not supported: expected HTTP/1.1 or HTTP/1.0");
  request_.method = method;
  request_.target = target;
  request_.version = version;
  const std::size_t q = target.find('?');
  auto path = percentDecode(target.substr(0, q), false);
  if (!path) return fail(400, "bad request target: a malformed %-escape or a control character");
  request_.path = std::move(*path);
  if (q != std::string_view::npos) {
    std::string_view query = target.substr(q + 1);
    while (!query.empty()) {
      const std::size_t amp = std::min(query.find('&'), query.size());
      const std::string_view pair = query.substr(0, amp);
      query.remove_prefix(std::min(amp + 1, query.size()));
      if (pair.empty()) continue;
      const std::size_t eq = std::min(pair.find('='), pair.size());
      auto k = percentDecode(pair.substr(0, eq), true);
      auto v = percentDecode(eq < pair.size() ? pair.substr(eq + 1) : "", true);
      if (!k || !v) return fail(400, "bad query: a malformed %-escape or a control character");
      request_.params.emplace(std::move(*k), std::move(*v));
    }
  }

  std::size_t pos = line_end + 2;
  int content_lengths = 0;
  while (line_end < head.size() && pos <= head.size()) {
    const std::size_t next = std::min(head.find("\r\n", pos), head.size());
    const std::string_view h = head.substr(pos, next - pos);
    pos = next + 2;
    if (h.empty()) continue;
    if (h.front() == ' ' || h.front() == '\t')
      return fail(400, "bad header: folded header lines are not accepted");
    const std::size_t colon = h.find(':');
    if (colon == std::string_view::npos || !isToken(h.substr(0, colon)))
      return fail(400, "bad header: expected 'Name: value' (no space before the colon)");
    const std::string_view value = trimSpaces(h.substr(colon + 1));
    for (unsigned char c : value)
      if ((c < 0x20 && c != '\t') || c == 0x7f)
        return fail(400, "bad header: a control character in a value");
    if (request_.headers.size() >= limits_.max_headers)
      return fail(431, "request header fields too large: more than " +
                           std::to_string(limits_.max_headers) + " headers");
    std::string name = lower(h.substr(0, colon));
    if (name == "transfer-encoding")
      return fail(501, "Transfer-Encoding is not supported: send the body with Content-Length");
    if (name == "content-length") {
      if (++content_lengths > 1) return fail(400, "bad request: more than one Content-Length");
      if (value.empty() || value.size() > 9 ||
          !std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return fail(400, "bad Content-Length: expected a whole number of bytes");
      body_length_ = std::stoul(std::string(value));
    }
    if (name == "host" && request_.hasHeader("host"))
      return fail(400, "bad request: more than one Host");
    request_.headers.emplace_back(std::move(name), std::string(value));
  }
  if (body_length_ > 0 && bodyless(request_.method))
    return fail(400, "bad request: " + request_.method + " takes no body");
  if (body_length_ > limits_.max_body) return fail(413, "request body too large");
  if (request_.method == "POST" && content_lengths == 0)
    return fail(411, "length required: a POST needs Content-Length");
  return State::kNeedMore;
}

HttpRequest HttpRequestParser::take() {
  HttpRequest r = std::move(request_);
  request_ = {};
  head_done_ = false;
  body_length_ = 0;
  state_ = State::kNeedMore;
  return r;
}

}  // namespace procam::console
