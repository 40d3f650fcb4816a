// One error vocabulary for the whole tree, after Pigweed's pw_status / pw_result: a code a
// program (and a test) can compare, plus a one-line message for the person at the terminal that
// names the thing and the fix ("cannot open /dev/gpiochip0: permission denied (add the user to
// group gpio)").
//
// Status is for start-up, shutdown and tools. It carries a std::string, so the hot path never
// builds one: per-frame calls return small enums and keep counters (vision::InitError,
// drivers::ReadResult).
#pragma once

#include <cerrno>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>

namespace fs {

// When to use which (the codes are a subset of Pigweed's / absl's canonical codes, same order):
enum class StatusCode : uint8_t {
  kOk = 0,
  kCancelled = 1,           // the person or a signal stopped the work before it finished
  kUnknown = 2,             // nothing better fits; avoid
  kInvalidArgument = 3,     // the input itself is wrong (a config value, a malformed file row)
  kDeadlineExceeded = 4,    // a device did not answer in time
  kNotFound = 5,            // a file, device, camera, chip or line that is not there
  kAlreadyExists = 6,       // something that must be unique is not (a pin used twice)
  kPermissionDenied = 7,    // the OS refused access (group membership, file mode)
  kResourceExhausted = 8,   // out of memory, buffers, disk or capacity
  kFailedPrecondition = 9,  // the input is fine but the system is not in the state it needs
                            // (a module built for another ABI, a flag that needs another)
  kAborted = 10,            // the work was interrupted by a fault it cannot continue past
  kOutOfRange = 11,         // a value outside the range the build or the key table allows
  kUnimplemented = 12,      // this build or device does not offer it (no video files on the board)
  kInternal = 13,           // a bug: an invariant of ours broke
  kUnavailable = 14,        // a device or file is there but cannot be used now; retrying may work
  kDataLoss = 15,           // a file or stream is truncated or corrupt, or a write did not land
};

// "ok", "invalid_argument", ... (for JSON and test failure output).
// StatusCodeFromErrno: the code for an errno value from open/ioctl/read/write (ENOENT ->
// kNotFound, EACCES -> kPermissionDenied, EBUSY -> kUnavailable, ENOSPC -> kResourceExhausted).
// Header-only, so the libcamera module kit (built on the board from a few files) needs no .cc.
inline const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kCancelled:
      return "cancelled";
    case StatusCode::kUnknown:
      return "unknown";
    case StatusCode::kInvalidArgument:
      return "invalid_argument";
    case StatusCode::kDeadlineExceeded:
      return "deadline_exceeded";
    case StatusCode::kNotFound:
      return "not_found";
    case StatusCode::kAlreadyExists:
      return "already_exists";
    case StatusCode::kPermissionDenied:
      return "permission_denied";
    case StatusCode::kResourceExhausted:
      return "resource_exhausted";
    case StatusCode::kFailedPrecondition:
      return "failed_precondition";
    case StatusCode::kAborted:
      return "aborted";
    case StatusCode::kOutOfRange:
      return "out_of_range";
    case StatusCode::kUnimplemented:
      return "unimplemented";
    case StatusCode::kInternal:
      return "internal";
    case StatusCode::kUnavailable:
      return "unavailable";
    case StatusCode::kDataLoss:
      return "data_loss";
  }
  return "unknown";
}

inline StatusCode StatusCodeFromErrno(int error_number) {
  switch (error_number) {
    case 0:
      return StatusCode::kUnknown;  // a failure reported without errno
    case ENOENT:
    case ENODEV:
    case ENXIO:
      return StatusCode::kNotFound;
    case EACCES:
    case EPERM:
    case EROFS:
      return StatusCode::kPermissionDenied;
    case EEXIST:
      return StatusCode::kAlreadyExists;
    case EINVAL:
    case ENOTDIR:
    case EISDIR:
    case ENAMETOOLONG:
      return StatusCode::kInvalidArgument;
    case ENOMEM:
    case ENOSPC:
    case EMFILE:
    case ENFILE:
    case EDQUOT:
      return StatusCode::kResourceExhausted;
    case ETIMEDOUT:
      return StatusCode::kDeadlineExceeded;
    case EINTR:
      return StatusCode::kCancelled;
    case EIO:
      return StatusCode::kDataLoss;
    case ENOTTY:
    case EOPNOTSUPP:
      return StatusCode::kUnimplemented;
    case EBUSY:
    case EAGAIN:
    default:
      return StatusCode::kUnavailable;
  }
}

// gtest prints codes by name ("not_found") instead of as raw bytes.
inline void PrintTo(StatusCode code, std::ostream* os) { *os << StatusCodeName(code); }

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Unknown(std::string m) { return {StatusCode::kUnknown, std::move(m)}; }
  static Status InvalidArgument(std::string m) {
    return {StatusCode::kInvalidArgument, std::move(m)};
  }
  static Status DeadlineExceeded(std::string m) {
    return {StatusCode::kDeadlineExceeded, std::move(m)};
  }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status AlreadyExists(std::string m) { return {StatusCode::kAlreadyExists, std::move(m)}; }
  static Status PermissionDenied(std::string m) {
    return {StatusCode::kPermissionDenied, std::move(m)};
  }
  static Status ResourceExhausted(std::string m) {
    return {StatusCode::kResourceExhausted, std::move(m)};
  }
  static Status FailedPrecondition(std::string m) {
    return {StatusCode::kFailedPrecondition, std::move(m)};
  }
  static Status Aborted(std::string m) { return {StatusCode::kAborted, std::move(m)}; }
  static Status OutOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
  static Status Unimplemented(std::string m) { return {StatusCode::kUnimplemented, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
  static Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
  static Status DataLoss(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
  // The code from errno (StatusCodeFromErrno), the message as given.
  static Status FromErrno(int error_number, std::string m) {
    return {StatusCodeFromErrno(error_number), std::move(m)};
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  // Empty when ok.
  const std::string& message() const { return message_; }

  // The same code with `context` in front of the message ("wearer profile " + ...).
  Status WithPrefix(const std::string& context) const {
    return ok() ? *this : Status(code_, context + message_);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status that says why there is none (pw_result, instead of out-parameters).
// Implicit from either, so `return Status::NotFound(...)` and `return value` both work.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}         // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (status_.ok()) status_ = Status::Internal("a Result was made from an ok Status");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  // Only when ok() (a bug otherwise).
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

namespace internal {
inline const Status& StatusOf(const Status& s) { return s; }
template <class T>
const Status& StatusOf(const Result<T>& r) {
  return r.status();
}
}  // namespace internal

}  // namespace fs

#define FS_STATUS_CONCAT_INNER(a, b) a##b
#define FS_STATUS_CONCAT(a, b) FS_STATUS_CONCAT_INNER(a, b)

// Returns the Status of `expr` (a Status or a Result) from the enclosing function when not ok.
#define FS_TRY(expr)                                               \
  do {                                                             \
    if (const auto& fs_try_result = (expr); !fs_try_result.ok()) { \
      return ::fs::internal::StatusOf(fs_try_result);              \
    }                                                              \
  } while (0)

// `FS_TRY_ASSIGN(auto source, OpenSource(...));` declares (or assigns) `lhs` from a Result's
// value, or returns its Status from the enclosing function.
#define FS_TRY_ASSIGN(lhs, expr) \
  FS_TRY_ASSIGN_IMPL(FS_STATUS_CONCAT(fs_try_assign_, __LINE__), lhs, expr)
#define FS_TRY_ASSIGN_IMPL(result, lhs, expr) \
  auto result = (expr);                       \
  if (!result.ok()) return result.status();   \
  lhs = std::move(result).value()
