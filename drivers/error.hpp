#pragma once
// The one error type of every drivers API: a code a caller can act on (retry, reconnect, give up)
// and a message naming the device, the command, the value and what was expected. Nothing thrown
// inside a backend (libgpiod's C++ binding, libcamera) crosses a drivers API: each backend
// catches at its edge and returns one of these.
#include <cstdint>
#include <expected>
#include <string>
#include <string_view>

namespace procam::drivers {

enum class ErrorCode : std::uint8_t {
  NotFound,          // no such device (yet): absent, unplugged, wrong name
  Permission,        // the device exists but this user may not open it (udev rules)
  Disconnected,      // it went away during use; the next call reconnects
  Timeout,           // no reply within the deadline
  SequenceMismatch,  // a reply echoed another message's sequence number
  Nack,              // the device refused the command
  Protocol,          // a reply that breaks the protocol (short, wrong length)
  ValidationBusy,    // the controller was still validating at the deadline
  ValidationFailed,  // the controller validated the sequence and rejected it
  InvalidArgument,   // the request cannot be expressed on this device
  Busy,              // the resource is held (a GPIO line already requested)
  Unsupported,       // the device lacks the feature
  Io,                // any other system error
};

std::string_view errorCodeName(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::Io;
  std::string message;
  // Device-specific detail: the DLPC350 validation status byte for ValidationFailed, errno for Io.
  std::uint32_t detail = 0;
};

template <typename T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> fail(ErrorCode code, std::string message, std::uint32_t detail = 0) {
  return std::unexpected(Error{code, std::move(message), detail});
}

// "2: No such file or directory" style text for errno values, thread-safe.
std::string errnoText(int err);
// ErrorCode for an errno from open()/ioctl() (ENOENT: NotFound, EACCES: Permission, ...).
ErrorCode codeForErrno(int err);

}  // namespace procam::drivers
