// SPDX-License-Identifier: BSD-3-Clause
// Pictures shared by the command-line reports and coopmap-viewer: the colour of a feature type,
// the heatmap colour scale, and the drawing of one keyframe's fitted features.
#pragma once

#include <coopmap/core/keyframe.h>
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>

#include <array>
#include <cstdint>
#include <vector>

namespace coopmap::apps {

/// An 8-bit RGB image, rows top to bottom (the layout of wxImage's data).
struct RgbImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes
};

/// RGB colour.
using Rgb = std::array<std::uint8_t, 3>;

/// The colour of a feature type (0..5 = l_w .. r_c) in every picture; -1: noise (grey).
[[nodiscard]] Rgb featureTypeColour(int type);

/// The heatmap colour of `v` on the scale [lo, hi] (viridis, clamped); NaN: light grey.
[[nodiscard]] Rgb heatmapColour(float v, float lo, float hi);

/// A keyframe's clusters and fitted features in the z-corrected sensor frame (one colour per
/// type, noise grey), the main line thick and black, the canonical 5x5 grid, a title and a
/// legend. `side`: pixels of the window_half-sized square.
[[nodiscard]] RgbImage drawKeyframeFeatures(const core::Keyframe& k,
                                            const features::KeyframeFeatures& f,
                                            const std::vector<features::Cluster>& clusters,
                                            double window_half,
                                            double canonical_size,
                                            int side = 800);

}  // namespace coopmap::apps
