#pragma once
/// @file A physics replay rendered off-screen, for `stowsim replay --frames`
/// and stowsim.replay(frames_dir=…) of the Python package.
///
/// Tested through `stowsim replay --frames` in tests/apps/replay_cli_test.cc.

#include <string>
#include <vector>

#include "core/blade.h"
#include "io/episode.h"
#include "validator/replay.h"

namespace stowsim::generator {

/// Renders `frames` (validator::ReplayOptions::on_frame) of a replay in the
/// episode's scene from its camera, the blade drawn red: frame_NNNNN.png and
/// replay.avi (MJPG, 30 fps) into `dir` (created). Throws std::runtime_error
/// when the video cannot be opened.
void RenderReplayFrames(const io::Episode& episode, const BladeSpec& blade,
                        const std::vector<validator::ReplayFrame>& frames, const std::string& dir);

}  // namespace stowsim::generator
