/// @file
/// @brief Plain-text, exactly round-tripping state I/O shared by every component that is saved in
/// a checkpoint. Each field is one line: a key, then its values. Doubles are written in the
/// shortest form that parses back to the same bits (std::to_chars), so text state is exact.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>

#include <wpg/core/error.hpp>
#include <wpg/core/types.hpp>

namespace wpg::detail {

inline void write_double(std::ostream& os, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  os.write(buffer, result.ptr - buffer);
}

inline std::string read_token(std::istream& is, std::string_view key) {
  std::string token;
  if (!(is >> token)) {
    throw FormatError("state: unexpected end of input while reading '" + std::string(key) + "'");
  }
  return token;
}

inline double read_double(std::istream& is, std::string_view key) {
  const std::string token = read_token(is, key);
  double value = 0.0;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec != std::errc{} || result.ptr != token.data() + token.size()) {
    throw FormatError("state: '" + std::string(key) + "' holds '" + token +
                      "', which is not a number");
  }
  return value;
}

inline std::uint64_t read_count(std::istream& is, std::string_view key) {
  const std::string token = read_token(is, key);
  std::uint64_t value = 0;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec != std::errc{} || result.ptr != token.data() + token.size()) {
    throw FormatError("state: '" + std::string(key) + "' holds '" + token +
                      "', which is not a non-negative integer");
  }
  return value;
}

/// Reads the next token and requires it to be `key`.
inline void expect_key(std::istream& is, std::string_view key) {
  const std::string token = read_token(is, key);
  if (token != key) {
    throw FormatError("state: expected field '" + std::string(key) + "' but found '" + token +
                      "'; the text was written by a different component or version");
  }
}

inline void write_scalar(std::ostream& os, std::string_view key, double value) {
  os << key << ' ';
  write_double(os, value);
  os << '\n';
}

inline double read_scalar(std::istream& is, std::string_view key) {
  expect_key(is, key);
  return read_double(is, key);
}

inline void write_count(std::ostream& os, std::string_view key, std::uint64_t value) {
  os << key << ' ' << value << '\n';
}

inline std::uint64_t read_count_field(std::istream& is, std::string_view key) {
  expect_key(is, key);
  return read_count(is, key);
}

/// "key 0" for no value, "key 1 v" for a finite value v.
inline void write_optional(std::ostream& os, std::string_view key,
                           const std::optional<double>& value) {
  os << key << ' ' << (value ? 1 : 0);
  if (value) {
    os << ' ';
    write_double(os, *value);
  }
  os << '\n';
}

inline std::optional<double> read_optional(std::istream& is, std::string_view key) {
  const std::uint64_t present = read_count_field(is, key);
  if (present > 1)
    throw FormatError("state: '" + std::string(key) + "' has a bad presence flag");
  if (present == 0)
    return std::nullopt;
  const double value = read_double(is, key);
  if (!std::isfinite(value))
    throw FormatError("state: '" + std::string(key) + "' is not finite");
  return value;
}

/// "key n v0 v1 ... v(n-1)"
template <class Derived>
void write_vector(std::ostream& os, std::string_view key, const Eigen::MatrixBase<Derived>& v) {
  os << key << ' ' << v.size();
  for (Index i = 0; i < v.size(); ++i) {
    os << ' ';
    write_double(os, v(i));
  }
  os << '\n';
}

/// Reads a vector written by write_vector into `v`, whose size the stored one must equal (a
/// dynamic `v` is sized by its owner beforehand): the text never decides what is allocated.
template <int N>
void read_vector(std::istream& is, std::string_view key, Vector<N>& v) {
  expect_key(is, key);
  const std::uint64_t n = read_count(is, key);
  if (n != static_cast<std::uint64_t>(v.size())) {
    throw FormatError("state: '" + std::string(key) + "' has " + std::to_string(n) +
                      " entries but this object has dimension " + std::to_string(v.size()));
  }
  for (Index i = 0; i < v.size(); ++i)
    v(i) = read_double(is, key);
}

}  // namespace wpg::detail
