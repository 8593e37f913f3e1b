#pragma once
/// @file The one reader of URDF files: the blade's (core/blade.h) and the
/// pod's (sim/pod.h), both through urdfdom.
///
/// Tested in tests/core/urdf_file_test.cc and by the urdf fuzz target
/// (tests/fuzz/urdf_fuzz.cc).

#include <string>

#include <urdf_model/model.h>
#include <urdf_world/types.h>

namespace stowsim {

/// The largest URDF file read: the shipped ones are a few KB.
inline constexpr size_t kMaxUrdfBytes = size_t{1} << 20;

/// Parses the URDF file at `path`. Throws InputError naming the file when it
/// cannot be read, is over kMaxUrdfBytes, is not UTF-8 text (checked before
/// urdfdom sees it: TinyXML 2.6, under urdfdom, reads past the end of its
/// buffer on some invalid UTF-8, docs/reliability.md), or is no URDF urdfdom
/// parses.
urdf::ModelInterfaceSharedPtr ReadUrdfFile(const std::string& path);

/// The offset of the first byte of `text` that does not begin or continue a
/// well-formed UTF-8 sequence (overlong forms, surrogates and code points over
/// U+10FFFF included), or text.size() when it is all UTF-8.
size_t FirstNonUtf8Byte(const std::string& text);

}  // namespace stowsim
