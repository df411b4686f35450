#include "core/util/error.h"

namespace illum {

const char* status_name(Status status) {
  switch (status) {
    case Status::ok: return "ok";
    case Status::invalid_argument: return "invalid argument";
    case Status::parse_error: return "parse error";
    case Status::io_error: return "I/O error";
    case Status::out_of_memory: return "out of memory";
    case Status::cancelled: return "cancelled";
    case Status::unsupported: return "unsupported";
    case Status::internal: return "internal error";
  }
  return "unknown status";
}

Error::Error(Status status, const std::string& where, const std::string& what)
    : std::runtime_error(where.empty() ? what : where + ": " + what), status_(status) {}

Error::Error(Status status, const std::string& what) : std::runtime_error(what), status_(status) {}

}  // namespace illum
