// The console's action JSON (docs/console.md, POST /api/action): the fuzzer's bytes are the body
// of an authorised request (tests/fuzz/fuzz_console.hpp), so every input reaches the action's
// parsing and checks: the JSON itself, the action name, who, the projector number, the pattern.
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_console.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  const std::string request =
      std::string("POST /api/action HTTP/1.1\r\nHost: {HOST}\r\n") + "Authorization: Bearer " +
      procam::fuzz::kConsoleToken +
      "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
      "\r\nConnection: close\r\n\r\n" + body;
  procam::fuzz::checkNoServerError(procam::fuzz::exchange(request));
  return 0;
}
