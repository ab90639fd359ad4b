// SPDX-License-Identifier: BSD-3-Clause
// The features of one keyframe as the viewer shows them, computed with libs/features and
// libs/similarity exactly as `coopmap match` does.
#pragma once

#include <coopmap/apps/all_params.h>
#include <coopmap/apps/drawing.h>
#include <coopmap/apps/match_job.h>
#include <coopmap/core/keyframe.h>
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/io/ply.h>
#include <coopmap/similarity/descriptor.h>

#include <vector>

namespace coopmap::viewer {

/// A keyframe as the feature and similarity stages see it (the same computation as
/// `coopmap match`, apps::analyzeKeyframe).
using FrameAnalysis = apps::KeyframeAnalysis;
using apps::analyzeKeyframe;

/// The keyframe's points in its sensor frame, coloured by height (3D turns; blue low, red
/// high) or in one colour (2D scans, at z = 0).
[[nodiscard]] std::vector<io::ColoredPoint> keyframeCloud(const core::Keyframe& kf);

/// The 2D feature picture of a keyframe (apps::drawKeyframeFeatures).
[[nodiscard]] apps::RgbImage drawFrameAnalysis(const core::Keyframe& kf,
                                               const FrameAnalysis& a,
                                               const apps::AllParams& params,
                                               int side = 600);

}  // namespace coopmap::viewer
