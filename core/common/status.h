#pragma once
/// Errors as values at every public boundary of core: a Status (code + message) and
/// StatusOr<T>, modelled on absl's so the server can map codes to gRPC one-to-one.

#include <string>
#include <utility>
#include <variant>

namespace modalfold {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     ///< bad input; the message names the offending field or element
  kNotFound,            ///< a file or an id that does not exist
  kFailedPrecondition,  ///< valid input in the wrong state (e.g. modes not computed yet)
  kNumericalFailure,    ///< a solver did not converge or met a singular system
  kCancelled,           ///< the caller's progress callback asked to stop
  kResourceExhausted,   ///< a configured limit was hit
  kInternal,            ///< a bug: an invariant of ours did not hold
  kAlreadyExists,       ///< an id the caller proposed is taken
  kUnavailable,         ///< a server could not be reached or is going away (worth a retry)
  kUnauthenticated,     ///< a server refused the caller's credentials
};

/// Short stable name of a code ("INVALID_ARGUMENT", ...), used in CLI and log lines.
const char* status_code_name(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok_status() { return {}; }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "CODE: message" for logs and the CLI's one-line errors.
  std::string to_string() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status invalid_argument(std::string message) {
  return {StatusCode::kInvalidArgument, std::move(message)};
}
inline Status not_found(std::string message) { return {StatusCode::kNotFound, std::move(message)}; }
inline Status failed_precondition(std::string message) {
  return {StatusCode::kFailedPrecondition, std::move(message)};
}
inline Status numerical_failure(std::string message) {
  return {StatusCode::kNumericalFailure, std::move(message)};
}
inline Status cancelled(std::string message) {
  return {StatusCode::kCancelled, std::move(message)};
}
inline Status internal_error(std::string message) {
  return {StatusCode::kInternal, std::move(message)};
}

/// A value or the Status that explains why there is none.
template <class T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : data_(std::move(value)) {}         // NOLINT: implicit by design, like absl
  StatusOr(Status status) : data_(std::move(status)) {}  // NOLINT

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(data_);
  }
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace modalfold

/// Propagates a non-ok Status out of the current function.
#define MODALFOLD_RETURN_IF_ERROR(expr)   \
  do {                                    \
    ::modalfold::Status status_ = (expr); \
    if (!status_.ok()) return status_;    \
  } while (false)
