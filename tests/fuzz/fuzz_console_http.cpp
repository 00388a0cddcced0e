// HTTP requests to the diagnostics console, as a client's bytes on a connection
// (tests/fuzz/fuzz_console.hpp): request lines, headers, the token, query strings, bodies, the
// image routes' kind and index, several requests kept alive on one connection.
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_console.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string request(reinterpret_cast<const char*>(data), size);
  procam::fuzz::checkNoServerError(procam::fuzz::exchange(request));
  return 0;
}
