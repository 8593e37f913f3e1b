#pragma once
/// @file What perception works from: one RGB-D view and an instance mask, the
/// camera, and the nominal pod box. Never the simulator's true meshes, so the
/// same code runs on real data.
///
/// Frames: camera C in OpenCV convention (core/camera.h), bin frame B
/// (DESIGN.md §3); X_BC is the camera pose in B. Depth in metres along the
/// optical axis, 0 = no return. Mask ids as core/pod_geometry.h: 0 background,
/// 1..5 wall faces (left, right, top, bottom, back), 6 lip, 10 + k object k.
///
/// Tested in tests/perception/backproject_test.cc (CheckObservation's refusals).

#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/option_checks.h"
#include "core/pod_geometry.h"

namespace stowsim::perception {

struct Observation {
  cv::Mat depth;  ///< CV_32FC1, metres; 0 or non-finite = no return
  cv::Mat mask;   ///< CV_8UC1 instance ids
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  PodGeometry pod;  ///< nominal interior box and lip (known for the pod type)
};

/// The rules `observation` breaks: intrinsics that are not a camera
/// (non-positive size or focal length, a non-finite centre), a non-finite
/// X_BC, depth that is not CV_32FC1 or whose size disagrees with the
/// intrinsics, a mask of the wrong size or type, or a mask that labels no wall
/// and no object ("empty"); none for a valid observation. Readers of a view
/// throw them as InputError "<source>: <field> = <value>, <rule>"
/// (ThrowInputErrorIfAny(source)).
OptionChecks CheckObservation(const Observation& observation);

}  // namespace stowsim::perception
