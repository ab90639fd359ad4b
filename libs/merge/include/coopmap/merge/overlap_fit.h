// SPDX-License-Identifier: BSD-3-Clause
// One map transform for a whole overlap (beyond the paper; doc/merge.md "Over the overlap").
#pragma once

#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <span>
#include <vector>

namespace coopmap::merge {

/// The rigid transform that best agrees with the frame pairs' own transforms.
struct OverlapFit {
    mrpt::poses::CPose2D T_mapa_mapb;  ///< B's map frame in A's
    /// Covariance of (x, y, phi) from the residuals, the pairs taken as independent.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
    std::vector<bool> inlier;  ///< per pair: kept by the outlier test
    std::size_t inliers = 0;
    double rms = 0;  ///< [m] RMS displacement of the inliers' anchor points, T against their own
};

/// Each frame pair k gives a transform T_k of B's map in A's, valid near its B keyframe, whose
/// sensor pose in B's map is at_b[k]. The result minimises
///   sum_k w_k sum_anchors |T x - T_k x|^2
/// (closed form, weighted 2D Procrustes), the anchors being the B sensor's position and the
/// points `arm` ahead, behind and to either side of it (so a pair's rotation counts, not only
/// where it puts its sensor). When local maps drift, pairs spread over the overlap disagree;
/// this is the transform with the smallest RMS error over all of them, not the one right at a
/// single neighbourhood. Outliers: the pairs whose own RMS anchor residual exceeds
/// max(outlier_factor x the median, min_outlier) are dropped and the fit repeated once.
/// Throws std::invalid_argument on empty input, mismatched sizes, negative weights or a zero sum.
[[nodiscard]] OverlapFit fitOverlap(std::span<const mrpt::poses::CPose2D> T_k,
                                    std::span<const mrpt::poses::CPose2D> at_b,
                                    std::span<const double> weights,
                                    double arm,
                                    double outlier_factor = 3.0,
                                    double min_outlier = 0.2);

}  // namespace coopmap::merge
