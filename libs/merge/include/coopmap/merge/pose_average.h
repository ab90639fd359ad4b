// SPDX-License-Identifier: BSD-3-Clause
// The weighted mean of rigid transforms (paper eq. 22-23, done on SE(3); METHOD_NOTES D).
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <span>

namespace coopmap::merge {

/// The weighted mean of rigid transforms: translations averaged with the weights, rotations by
/// the quaternion eigenvector method (Markley et al. 2007: the rotation maximising
/// sum w_i (q . q_i)^2, which is insensitive to the sign of each q_i). Beyond the paper: eq. 23
/// averages the matrices entry by entry, which is not a rotation in general. Weights must be
/// >= 0 with a positive sum; throws std::invalid_argument otherwise or on empty input.
[[nodiscard]] mrpt::poses::CPose3D weightedMean(std::span<const mrpt::poses::CPose3D> poses,
                                                std::span<const double> weights);

/// Weights G_i = 1 / score_i (eq. 22), scores clamped below at `min_score` so that a perfect
/// alignment does not take all the weight.
[[nodiscard]] std::vector<double> inverseScoreWeights(std::span<const double> scores,
                                                      double min_score = 1e-4);

}  // namespace coopmap::merge
