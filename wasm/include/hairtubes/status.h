// Errors are data: every stage returns a Status (or a Result<T>), never throws across a boundary.
#pragma once
#include <string>
#include <utility>

namespace hairtubes {

enum class StatusCode {
  Ok = 0,
  InvalidArgument,   // a parameter is out of range
  ParseError,        // the file could not be read (names line/offset in the message)
  EmptyMesh,         // no usable faces
  NonFinite,         // NaN/Inf coordinates in a tube
  UnsupportedTopology,  // branching, several loops at one end, non-manifold, genus-1 ring...
  NoValidField,      // no field passed the isoline validity test (docs/method.md §3)
  SolverFailed,      // the eigen or linear solve did not converge
  ResourceLimit,     // over a limit of params.limits (strand memory, vertices per tube), or out of memory
  Internal,          // a bug: an exception that should not happen
};

const char* toString(StatusCode code);

struct Status {
  StatusCode code = StatusCode::Ok;
  std::string message;  // human readable, names the problem
  int tube = -1;        // the tube it concerns, -1 for the whole groom

  bool ok() const { return code == StatusCode::Ok; }
  static Status success() { return {}; }
  static Status error(StatusCode c, std::string msg, int tube = -1) {
    return Status{c, std::move(msg), tube};
  }
};

// A value or the reason there is none. `value` is meaningful only when status.ok().
template <class T>
struct Result {
  Status status;
  T value{};

  bool ok() const { return status.ok(); }
  static Result success(T v) { return Result{Status::success(), std::move(v)}; }
  static Result failure(Status s) { return Result{std::move(s), T{}}; }
};

}  // namespace hairtubes
