/// @file
/// @brief wpg's exception types and the argument checks that produce their messages.
///
/// Input from users, files and rigs is always checked and throws one of these types. Internal
/// invariants use assert(). Expected outcomes of a run (a rig timeout, a NaN reward, a rejected
/// stroke) are reported in values, not thrown.
#pragma once

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include <wpg/core/types.hpp>

namespace wpg {

/// A parameter or argument is invalid. The message names the component, the field and the value.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Text that wpg reads back (a checkpoint, a state dump) is corrupt or belongs to something else.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be created, read or written. The message names the file and the reason.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A call came in the wrong order, for example `tell()` without a pending `ask()`.
class LogicError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {

/// Formats a value the way error messages print it; a double in the shortest text that parses
/// back to it (0.3, not 0.29999999999999999).
template <class T>
std::string to_text(const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
  } else {
    std::ostringstream os;
    os << value;
    return os.str();
  }
}

/// Throws Error (InvalidArgument or a type derived from it)
/// "<component>: <field> must be <requirement> (got <value>)".
template <class Error = InvalidArgument, class T>
[[noreturn]] void fail(std::string_view component, std::string_view field,
                       std::string_view requirement, const T& value) {
  std::string message;
  message.append(component).append(": ").append(field).append(" must be ");
  message.append(requirement).append(" (got ").append(to_text(value)).append(")");
  throw Error(message);
}

inline void require_finite(std::string_view component, std::string_view field, double value) {
  if (!std::isfinite(value))
    fail(component, field, "finite", value);
}

inline void require_positive(std::string_view component, std::string_view field, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    fail(component, field, "finite and > 0", value);
}

inline void require_non_negative(std::string_view component, std::string_view field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value))
    fail(component, field, "finite and >= 0", value);
}

/// Requires lo <= value <= hi (and not NaN).
inline void require_in_closed(std::string_view component, std::string_view field, double value,
                              double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    fail(component, field, "in [" + to_text(lo) + ", " + to_text(hi) + "]", value);
  }
}

/// Requires lo < value <= hi (and not NaN).
inline void require_in_half_open(std::string_view component, std::string_view field, double value,
                                 double lo, double hi) {
  if (!(value > lo && value <= hi)) {
    fail(component, field, "in (" + to_text(lo) + ", " + to_text(hi) + "]", value);
  }
}

/// Requires every coefficient of an Eigen expression to be finite; names the first bad index.
template <class Derived>
void require_all_finite(std::string_view component, std::string_view field, const Derived& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) {
      fail(component, std::string(field) + "[" + std::to_string(i) + "]", "finite", v(i));
    }
  }
}

/// Throws IoError "<what>: <the reason errno gives>" after a failed system call.
[[noreturn]] inline void fail_errno(std::string_view what) {
  const int error = errno;
  throw IoError(std::string(what) + ": " + std::strerror(error));
}

/// value <= limit up to rounding (a relative 8 epsilon): a stroke scaled to a peak equal to a
/// limit may land an ulp or two above it, and must still pass.
inline bool within_limit(double value, double limit) noexcept {
  return value <= limit + 8.0 * std::numeric_limits<double>::epsilon() * std::abs(limit);
}

}  // namespace detail
}  // namespace wpg
