#pragma once
/// @file Where stowsim's data is: the shipped assets/ (blade, pod, item
/// meshes), config/ and scenes/. One lookup, used by the CLI, the Python
/// package and the tools alike.

#include <string>

namespace stowsim {

/// The directory holding assets/, config/ and scenes/, the first of
///  1. $STOWSIM_ROOT, when set and not empty (taken as it is, unchecked:
///     a user's own tree of data);
///  2. the installed share directory beside the code that calls this: for the
///     CLI installed as <prefix>/bin/stowsim, <prefix>/share/stowsim (what
///     `cmake --install` writes); for the Python extension
///     <package>/stowsim/_core*.so, <package>/stowsim/share (what the Python
///     install and the wheel carry), and for the wheel's CLI
///     <package>/stowsim/bin/stowsim that same <package>/stowsim/share;
///  3. the source tree this was built from;
/// taking 2 and 3 only when they hold assets/blade.urdf. The code's file is
/// the shared object or executable holding this function (dladdr), so the
/// lookup needs no argument. Throws std::runtime_error naming the places
/// looked at when none holds the data.
std::string StowsimRoot();

/// StowsimRoot() + "/assets/blade.urdf": the blade every command uses.
std::string BladeUrdfPath();

}  // namespace stowsim
