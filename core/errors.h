#pragma once
/// @file Error types shared by every module.
///
/// Three kinds of error (STYLE.md §4): a broken internal invariant is an assert;
/// bad user input (a config, mesh, shard or prediction file) throws InputError,
/// whose message names the file, the field, the value and the rule; the CLI
/// prints that message as one line and exits with code 2.
///
/// Tested through every bad-input test (tests/testing/input_error.h); the message form in
/// tests/core/config_reader_test.cc.

#include <stdexcept>
#include <string>

namespace stowsim {

/// Bad user input. `what()` is a single line: "<file>: <field> = <value>, <rule>".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// Formats and throws the standard message "<file>: <field> = <value>, <rule>".
[[noreturn]] void ThrowInputError(const std::string& file, const std::string& field,
                                  const std::string& value, const std::string& rule);

}  // namespace stowsim
