// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/trajectory_metrics.h"

#include <mrpt/math/CMatrixFixed.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace coopmap::eval {
using mrpt::poses::CPose3D;

std::vector<PosePair> associate(const core::Trajectory& est,
                                const core::Trajectory& gt,
                                double max_gap) {
    std::vector<PosePair> out;
    const bool gt_sparser = gt.size() <= est.size();
    const auto& sparse = gt_sparser ? gt : est;
    const auto& dense = gt_sparser ? est : gt;
    out.reserve(sparse.size());
    for (const auto& p : sparse) {
        const auto q = dense.interpolate(p.t, max_gap);
        if (!q) continue;
        out.push_back(gt_sparser ? PosePair{p.t, *q, p.pose} : PosePair{p.t, p.pose, *q});
    }
    return out;
}

CPose3D alignPositions(const std::vector<PosePair>& pairs) {
    if (pairs.size() < 3) return {};
    Eigen::Matrix3Xd src(3, pairs.size()), dst(3, pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        const auto& e = pairs[i].est;
        const auto& g = pairs[i].gt;
        src.col(static_cast<Eigen::Index>(i)) << e.x(), e.y(), e.z();
        dst.col(static_cast<Eigen::Index>(i)) << g.x(), g.y(), g.z();
    }
    const Eigen::Matrix4d T = Eigen::umeyama(src, dst, false);
    mrpt::math::CMatrixDouble44 M;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) M(r, c) = T(r, c);
    return CPose3D(M);
}

TrajectoryMetrics evaluateTrajectory(const core::Trajectory& est,
                                     const core::Trajectory& gt,
                                     const EvalParams& params) {
    const auto pairs = associate(est, gt, params.interpolation_max_gap);
    if (pairs.size() < 2)
        throw std::invalid_argument("evaluateTrajectory: fewer than 2 poses overlap in time");
    TrajectoryMetrics m;
    m.matched = pairs.size();

    // ATE after the best rigid alignment of the positions.
    const CPose3D T_gt_est = alignPositions(pairs);
    double sum2 = 0;
    for (const auto& p : pairs) {
        const double e = (T_gt_est + p.est).translation().distanceTo(p.gt.translation());
        sum2 += e * e;
        m.ate_max = std::max(m.ate_max, e);
    }
    m.ate_rmse = std::sqrt(sum2 / static_cast<double>(pairs.size()));

    // Cumulative true path length at every pair.
    std::vector<double> dist(pairs.size(), 0.0);
    for (std::size_t i = 1; i < pairs.size(); ++i)
        dist[i] = dist[i - 1] + pairs[i].gt.translation().distanceTo(pairs[i - 1].gt.translation());
    m.path_length = dist.back();

    // End point: both trajectories re-expressed from their first pose.
    const CPose3D est_rel = pairs.back().est - pairs.front().est;
    const CPose3D gt_rel = pairs.back().gt - pairs.front().gt;
    m.endpoint_error = est_rel.translation().distanceTo(gt_rel.translation());
    m.endpoint_percent = m.path_length > 0 ? 100.0 * m.endpoint_error / m.path_length : 0.0;

    // Relative translation error over segments of segment_length metres of true path.
    double rpe_sum = 0;
    std::size_t j = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        j = std::max(j, i);
        while (j < pairs.size() && dist[j] - dist[i] < params.segment_length) ++j;
        if (j >= pairs.size()) break;
        const CPose3D d_est = pairs[j].est - pairs[i].est;
        const CPose3D d_gt = pairs[j].gt - pairs[i].gt;
        const CPose3D err = d_gt - d_est;  // (d_est)^-1 (+) d_gt
        rpe_sum += err.translation().norm() / (dist[j] - dist[i]);
        ++m.rpe_segments;
    }
    m.rpe_percent = m.rpe_segments ? 100.0 * rpe_sum / static_cast<double>(m.rpe_segments) : 0.0;
    return m;
}

}  // namespace coopmap::eval
