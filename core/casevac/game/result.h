// Expected failures as values.
//
// Bad scenarios, bad rules, limits and solver trouble are ordinary outcomes in casevac, so the core
// returns them as `Result<T>` (a value or an `Error` with a code and a one-line message naming the
// field and the problem). No exception crosses the core API: Emscripten's default build aborts on
// throw, and the same code runs natively and in WebAssembly.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "casevac/game/check.h"

namespace casevac {

enum class ErrorCode {
  kInvalidInput,   ///< a scenario, rule set or parameter is malformed or inconsistent
  kLimitExceeded,  ///< valid, but beyond a documented size limit
  kNotConverged,   ///< an iterative computation hit its iteration limit
  kInternal,       ///< a failure that is not the caller's fault
};

struct Error {
  ErrorCode code = ErrorCode::kInvalidInput;
  std::string message;
};

/// Shorthand for the common error kind.
inline Error invalid_input(std::string message) {
  return Error{ErrorCode::kInvalidInput, std::move(message)};
}

/// `text` on one line: control characters escaped (\n, \t, \xNN).
std::string one_line(std::string_view text);

/// User text for a one-line message: control characters escaped as one_line does, and cut
/// after 80 bytes ("...").
std::string shortened(std::string_view text);

/// shortened(text) in single quotes.
std::string in_quotes(std::string_view text);

/// The value of a `Result` that carries no payload.
struct Ok {};

/// A value of type T or an Error. Access to the wrong alternative is a programmer error.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    CASEVAC_ASSERT(ok());
    return std::get<0>(v_);
  }
  T& value() & {
    CASEVAC_ASSERT(ok());
    return std::get<0>(v_);
  }
  T&& value() && {
    CASEVAC_ASSERT(ok());
    return std::get<0>(std::move(v_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const {
    CASEVAC_ASSERT(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

}  // namespace casevac

#define CASEVAC_CONCAT_INNER(a, b) a##b
#define CASEVAC_CONCAT(a, b) CASEVAC_CONCAT_INNER(a, b)

/// `CASEVAC_TRY(auto x, expr);` assigns the value of a Result or returns its error.
#define CASEVAC_TRY(lhs, expr)                            \
  auto CASEVAC_CONCAT(try_result_, __LINE__) = (expr);    \
  if (!CASEVAC_CONCAT(try_result_, __LINE__))             \
    return CASEVAC_CONCAT(try_result_, __LINE__).error(); \
  lhs = std::move(CASEVAC_CONCAT(try_result_, __LINE__)).value()

/// `CASEVAC_CHECK_OK(expr);` returns the error of a failed Result.
#define CASEVAC_CHECK_OK(expr)                        \
  do {                                                \
    auto&& check_result_ = (expr);                    \
    if (!check_result_) return check_result_.error(); \
  } while (false)
