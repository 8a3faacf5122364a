// Status and StatusOr: the error vocabulary of every per-sweep and per-message path.
//
// A Status is a code from a closed, frozen list plus a human-readable message. Functions
// that can fail at run time (bad input from files or the network, I/O) return Status or
// StatusOr<T>; exceptions are reserved for broken preconditions at construction time.
// Codes are frozen: never renumber, only append.
#pragma once

#include <cassert>
#include <optional>
#include <ostream>
#include <string>
#include <utility>

namespace v2v {

enum class StatusCode : int {
  kOk = 0,
  kInvalidArgument = 1,   // caller gave a malformed or out-of-range value
  kOutOfRange = 2,        // index / time / region outside what exists
  kNotFound = 3,          // a named thing (file, actor, key) does not exist
  kIoError = 4,           // the OS refused a read or write
  kDataLoss = 5,          // stored or received bytes are corrupt or truncated
  kFailedPrecondition = 6,// the object is not in a state that allows the call
  kUnavailable = 7,       // a resource is temporarily missing (peer, device)
  kInternal = 8,          // a bug: an invariant of ours did not hold
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "INVALID_ARGUMENT: beams must be in [1, 256], got 0"
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline std::ostream& operator<<(std::ostream& os, const Status& s) { return os << s.ToString(); }

inline Status InvalidArgumentError(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status OutOfRangeError(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
inline Status NotFoundError(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status DataLossError(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
inline Status FailedPreconditionError(std::string m) { return {StatusCode::kFailedPrecondition, std::move(m)}; }
inline Status InternalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// Either a value or a non-OK Status. Accessing value() of an error is a precondition bug.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    assert(!status_.ok() && "StatusOr built from an OK Status without a value");
    if (status_.ok()) status_ = InternalError("StatusOr constructed from OK status without value");
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  const T& value() const& { assert(ok()); return *value_; }
  T& value() & { assert(ok()); return *value_; }
  T&& value() && { assert(ok()); return std::move(*value_); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace v2v

#define V2V_STATUS_CONCAT_INNER_(a, b) a##b
#define V2V_STATUS_CONCAT_(a, b) V2V_STATUS_CONCAT_INNER_(a, b)

// Returns the Status from the enclosing function if `expr` is not OK.
#define V2V_RETURN_IF_ERROR(expr)                  \
  do {                                             \
    ::v2v::Status v2v_status_tmp_ = (expr);        \
    if (!v2v_status_tmp_.ok()) return v2v_status_tmp_; \
  } while (0)

// `V2V_ASSIGN_OR_RETURN(auto x, MakeX());` declares x from a StatusOr or returns its error.
#define V2V_ASSIGN_OR_RETURN(lhs, expr) \
  V2V_ASSIGN_OR_RETURN_IMPL_(V2V_STATUS_CONCAT_(v2v_statusor_, __LINE__), lhs, expr)
#define V2V_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.ok()) return tmp.status();              \
  lhs = std::move(tmp).value()
