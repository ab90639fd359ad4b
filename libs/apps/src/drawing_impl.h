// SPDX-License-Identifier: BSD-3-Clause
// OpenCV versions of the pictures of coopmap/apps/drawing.h (for the PNG writers).
#pragma once

#include <opencv2/core.hpp>

#include "coopmap/apps/drawing.h"

namespace coopmap::apps {

/// drawKeyframeFeatures as a BGR cv::Mat.
[[nodiscard]] cv::Mat drawKeyframeFeaturesBgr(const core::Keyframe& k,
                                              const features::KeyframeFeatures& f,
                                              const std::vector<features::Cluster>& clusters,
                                              double window_half,
                                              double canonical_size,
                                              int side = 800);

/// heatmapColour as a BGR vector.
[[nodiscard]] cv::Vec3b heatmapColourBgr(float v, float lo, float hi);

}  // namespace coopmap::apps
