#include "drivers/error.hpp"

#include <cerrno>
#include <cstring>

namespace procam::drivers {

std::string_view errorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::NotFound:
      return "not found";
    case ErrorCode::Permission:
      return "permission denied";
    case ErrorCode::Disconnected:
      return "disconnected";
    case ErrorCode::Timeout:
      return "timeout";
    case ErrorCode::SequenceMismatch:
      return "sequence mismatch";
    case ErrorCode::Nack:
      return "nack";
    case ErrorCode::Protocol:
      return "protocol";
    case ErrorCode::ValidationBusy:
      return "validation busy";
    case ErrorCode::ValidationFailed:
      return "validation failed";
    case ErrorCode::InvalidArgument:
      return "invalid argument";
    case ErrorCode::Busy:
      return "busy";
    case ErrorCode::Unsupported:
      return "unsupported";
    case ErrorCode::Io:
      return "io";
  }
  return "?";
}

std::string errnoText(int err) {
  char buf[128];
  // GNU strerror_r returns the message pointer (which may or may not be buf).
  const char* msg = strerror_r(err, buf, sizeof buf);
  return std::to_string(err) + ": " + msg;
}

ErrorCode codeForErrno(int err) {
  switch (err) {
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return ErrorCode::NotFound;
    case EACCES:
    case EPERM:
      return ErrorCode::Permission;
    case EBUSY:
      return ErrorCode::Busy;
    case ETIMEDOUT:
      return ErrorCode::Timeout;
    case EINVAL:
      return ErrorCode::InvalidArgument;
    case ENOTTY:
    case EOPNOTSUPP:
      return ErrorCode::Unsupported;
    default:
      return ErrorCode::Io;
  }
}

}  // namespace procam::drivers
