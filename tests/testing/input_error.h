#pragma once
/// @file Test support: the one-line message of the InputError a call throws.

#include <exception>
#include <string>

#include <gtest/gtest.h>

#include "core/errors.h"

namespace stowsim::testing {

/// The message of the InputError `f` throws ("" and a test failure if none).
template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return "";
}

}  // namespace stowsim::testing
