// SPDX-License-Identifier: BSD-3-Clause
// The final ICP of a (possibly nudged) pair: libs/registration's point-to-line ICP between the
// 2D structure points of the keyframes around each side of the pair.
#pragma once

#include <coopmap/apps/all_params.h>
#include <coopmap/registration/icp_2d.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <span>
#include <vector>

#include "coopmap/viewer/review_data.h"

namespace coopmap::viewer {

/// The 2D structure points (FrameAnalysis descriptor points) of the keyframes within `radius`
/// positions of `centre`, in the levelled sensor frame of keyframe `centre`.
[[nodiscard]] std::vector<Eigen::Vector2d> submapPoints2D(const RobotData& robot,
                                                          int centre,
                                                          int radius,
                                                          const apps::AllParams& params);

/// Outcome of refineTransform.
struct RefineResult {
    mrpt::poses::CPose2D T_a_b;  ///< after ICP
    registration::Icp2DResult icp;
    double score = 0;             ///< [m^2] mean of the two one-way mean squared distances
    double matched_fraction = 0;  ///< the smaller of the two one-way matched fractions
};

/// Aligns points_b (B's frame) to points_a (A's frame) from `initial` = T_a_b with the ICP
/// settings of [similarity.icp], and scores the result both ways within
/// score_match_distance. Throws std::invalid_argument if either cloud is empty.
[[nodiscard]] RefineResult refineTransform(std::span<const Eigen::Vector2d> points_a,
                                           std::span<const Eigen::Vector2d> points_b,
                                           const mrpt::poses::CPose2D& initial,
                                           const similarity::IcpEvalParams& params);

}  // namespace coopmap::viewer
