// SPDX-License-Identifier: BSD-3-Clause
// The keyframes of a robot, from a local-map folder (keyframes.simplemap) or straight from a
// rawlog (every N-th LiDAR frame or laser scan).
#pragma once

#include <coopmap/core/keyframe.h>

#include <filesystem>
#include <functional>
#include <string>

namespace coopmap::apps {

/// Where the keyframes come from.
struct KeyframeSourceInfo {
    std::string kind;          ///< "localmap" or "rawlog"
    std::string sensor_label;  ///< rawlog: the LiDAR / laser used
    int keyframe_every = 0;    ///< frames between keyframes (localmap: from stats.json if given)
    std::size_t frames = 0;    ///< rawlog: LiDAR frames or scans of that sensor read
    std::size_t keyframes = 0;
};

/// Calls `fn` for every keyframe of `input`, in order:
/// - a local-map folder: the observations of keyframes.simplemap (index k; frame index
///   k * keyframe_every, keyframe_every from stats.json or else `keyframe_every`; T_map_sensor
///   from the simplemap);
/// - a rawlog: frame i of the first LiDAR or laser sensor found (frames counted from 0) is
///   keyframe i / keyframe_every when i % keyframe_every == 0 (T_map_sensor identity).
/// Throws std::runtime_error naming the file on bad input (missing, unreadable, no keyframes).
KeyframeSourceInfo forEachKeyframe(const std::filesystem::path& input,
                                   int keyframe_every,
                                   const std::function<void(core::Keyframe&&)>& fn);

/// The file name of the recording behind `input`: a rawlog's own name, or for a local-map folder
/// the `input` of its stats.json; empty if unknown. Ties a keyframe source to its robot in a
/// truth.json (`rawlog`).
[[nodiscard]] std::string recordingName(const std::filesystem::path& input);

}  // namespace coopmap::apps
