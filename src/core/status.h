#pragma once
// Status and Result<T>: how src/ reports errors. Exceptions are used only at the binding boundary.
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace bn {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // a value out of range, an unknown key, a bad command-line flag
  kNotFound,         // a missing file or id
  kIoError,          // a read or write that failed
  kParseError,       // a file whose content does not parse (names file and line or field)
  kUnavailable,      // a remote service that did not answer
  kInternal,
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "parse error: <message>"
  std::string ToString() const;
  // Prefixes context, e.g. status.With("episode 12") -> "episode 12: <message>".
  Status With(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status ParseError(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
inline Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// A value or the Status explaining why there is none.
template <class T>
class Result {
 public:
  Result(T value) : data_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Status status) : data_(std::move(status)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(data_);
  }
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace bn

#define BN_CONCAT_INNER(a, b) a##b
#define BN_CONCAT(a, b) BN_CONCAT_INNER(a, b)

// Returns the Status from the enclosing function when it is not ok.
#define BN_RETURN_IF_ERROR(expr)             \
  do {                                       \
    ::bn::Status bn_status_ = (expr);        \
    if (!bn_status_.ok()) return bn_status_; \
  } while (0)

// BN_ASSIGN_OR_RETURN(auto x, MakeX()); returns the error Status when MakeX() failed.
#define BN_ASSIGN_OR_RETURN(lhs, expr) BN_ASSIGN_OR_RETURN_IMPL(BN_CONCAT(bn_result_, __LINE__), lhs, expr)
#define BN_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                             \
  if (!tmp.ok()) return tmp.status();            \
  lhs = std::move(tmp).value()
