#pragma once
/// @file What every fuzz target of tests/fuzz/ shares (docs/reliability.md).
///
/// A target is one function, LLVMFuzzerTestOneInput, that hands its bytes to
/// one reader of outside data. Two programs are built from each:
///   - with STOWSIM_FUZZ=ON (clang, -fsanitize=fuzzer,address,undefined), a
///     libFuzzer program that explores inputs for as long as it is told;
///   - in every other build, the same function behind the plain driver
///     (driver_main.cc), which runs the files of the target's corpus and its
///     regression inputs once each: the CTest tests fuzz_<target>_corpus, in
///     the release and the sanitizer jobs.
/// A reader may refuse an input only with InputError (one line naming the
/// file, field, value and rule): any other exception, a crash or a sanitizer
/// report is a finding.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/errors.h"

namespace stowsim::fuzz {

/// A folder of this process's own for the files a target writes
/// ($TMPDIR or /tmp, then stowsim_fuzz_<pid>), created on first use.
std::string ScratchDir();

/// Writes `size` bytes at `data` to ScratchDir()/`name` and returns its path.
std::string WriteScratch(const std::string& name, const uint8_t* data, size_t size);

/// The bytes as text (YAML, URDF, OBJ readers take a string).
inline std::string AsText(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// The dynamic type of `e`, demangled ("YAML::BadConversion").
std::string TypeName(const std::exception& e);

/// Prints "fuzz <target>: <what>" to stderr and aborts.
[[noreturn]] void FailWith(const char* target, const std::string& what);

/// Runs `read`; an InputError is the refusal a bad input must get, and any
/// other exception aborts the process with its message, so that libFuzzer and
/// the driver both report it as a finding.
template <typename Read>
void RefusesOnlyWithInputError(const char* target, Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    FailWith(target, TypeName(e) + ": " + e.what());
  } catch (...) {
    FailWith(target, "an exception that is not a std::exception");
  }
}

}  // namespace stowsim::fuzz
