// The message of the exception a callable throws, for the tests of bad input.
#pragma once

#include <string>
#include <string_view>
#include <utility>

#include <gtest/gtest.h>

#include <wpg/core/error.hpp>

namespace wpg::testing {

/// The message of what f() throws as E; a test failure and "no exception" if it returns. Any
/// other exception propagates, which fails the test.
template <class E, class F>
std::string error_message(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "no exception";
}

/// What f() throws as wpg::InvalidArgument (error_message()).
template <class F>
std::string invalid_argument_message(F&& f) {
  return error_message<wpg::InvalidArgument>(std::forward<F>(f));
}

/// Expects f() to throw wpg::InvalidArgument with `fragment` in its message.
template <class F>
void expect_invalid_argument(F&& f, std::string_view fragment) {
  const std::string message = invalid_argument_message(std::forward<F>(f));
  EXPECT_NE(message.find(fragment), std::string::npos)
      << "expected InvalidArgument mentioning '" << fragment << "'; got: " << message;
}

}  // namespace wpg::testing
