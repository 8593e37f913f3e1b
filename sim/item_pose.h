#pragma once
/// @file How a settled item rests: standing, leaning or lying.

#include <algorithm>
#include <cmath>

#include "sim/scene.h"

namespace stowsim::sim {

enum class ItemPose { kStanding, kLeaning, kLying };

/// Leaning when none of the item's axes is within 10 deg of vertical; else
/// lying when its vertical axis is its shortest, standing when it is not.
inline ItemPose PoseOf(const SceneItem& item) {
  int up = 0;
  double best = -1;
  for (int a = 0; a < 3; ++a) {
    const double c = std::abs(item.X_BI.linear().col(a).z());
    if (c > best) best = c, up = a;
  }
  if (best < std::cos(10.0 * M_PI / 180.0)) return ItemPose::kLeaning;
  int shortest = 0;
  item.scale.minCoeff(&shortest);
  return up == shortest ? ItemPose::kLying : ItemPose::kStanding;
}

}  // namespace stowsim::sim
