#pragma once
/// @file Constants shared by model/ sources (one definition, so that the
/// unity build of model/ can put any two sources in one translation unit).

namespace stowsim::model::internal {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace stowsim::model::internal
