#pragma once
// Output files named on the command line: their directory is made before any
// work, so a long run cannot end by failing to write what it computed.

#include <string>

namespace stowsim::apps {

/// Creates the directory that will hold `path` (given as option `option`) and
/// its parents when missing. Throws InputError, naming the directory, the option
/// and the value, when that directory cannot be made.
void CreateOutputDirectory(const std::string& path, const std::string& option);

}  // namespace stowsim::apps
