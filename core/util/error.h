#pragma once
// The one error type thrown inside the core library. Front ends (the CLI's
// main and the C ABI wrappers) are the only places that turn it into an exit
// code or a status; nothing else catches it.
#include <stdexcept>
#include <string>

namespace illum {

// Numeric values are part of the C ABI (illum.h mirrors them): never renumber.
enum class Status : int {
  ok = 0,
  invalid_argument = 1,  // a caller passed something out of range or malformed
  parse_error = 2,       // a scene file is not valid JSON or does not follow the format
  io_error = 3,          // a file could not be read or written
  out_of_memory = 4,     // the request exceeds the memory cap, or allocation failed
  cancelled = 5,         // the caller asked to stop
  unsupported = 6,       // valid, but not implemented by this method or build
  internal = 7,          // a bug: an invariant did not hold
};

const char* status_name(Status status);

class Error : public std::runtime_error {
 public:
  // `where` names the location: a JSON path ("objects[3].mesh.triangles[17]"),
  // an argument ("--samples") or a property; it is prefixed to the message.
  Error(Status status, const std::string& where, const std::string& what);
  Error(Status status, const std::string& what);

  Status status() const noexcept { return status_; }

 private:
  Status status_;
};

}  // namespace illum
