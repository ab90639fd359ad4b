// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/merge_eval.h"

#include <coopmap/eval/match_eval.h>
#include <coopmap/eval/trajectory_metrics.h>
#include <mrpt/poses/CPose3DQuat.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace coopmap::eval {
using mrpt::poses::CPose3D;

namespace {

double rotationAngle(const CPose3D& d) {
    const mrpt::poses::CPose3DQuat q(d);
    return 2 * std::acos(std::min(1.0, std::abs(q.quat().r())));
}

/// [m] of true path between times t0 and t1 (positions of the truth inside, plus the ends).
double truePathBetween(const RobotTruth& truth,
                       const core::Trajectory& est,
                       double t0,
                       double t1,
                       const EvalParams& params) {
    if (t1 < t0) std::swap(t0, t1);
    std::vector<mrpt::math::TPoint3D> pts;
    if (const auto p = truePoseAt(truth, est, t0, params)) pts.push_back(p->translation());
    for (const auto& s : truth.T_world_sensor)
        if (s.t > t0 && s.t < t1) pts.push_back(s.pose.translation());
    if (const auto p = truePoseAt(truth, est, t1, params)) pts.push_back(p->translation());
    double len = 0;
    for (std::size_t k = 1; k < pts.size(); ++k) len += pts[k].distanceTo(pts[k - 1]);
    return len;
}

/// The least RMS of |T p_k - q_k| over planar rigid T (x, y, yaw by Eigen::umeyama on the
/// horizontal positions, z by the mean height difference: the merge's own degrees of freedom),
/// p_k = lb[k]'s position, q_k = q[k]'s, and the RMS rotation error of T + lb[k] against q[k]
/// there ([m], [rad]). nullopt for fewer than 3 pairs, all B keyframes at one place, or 3D
/// poses (tilted: the merge levels 3D maps by their floors, more freedom than a planar T).
std::optional<std::pair<double, double>> rigidBound(const std::vector<CPose3D>& lb,
                                                    const std::vector<CPose3D>& q) {
    if (lb.size() < 3) return std::nullopt;
    const auto tilted = [](const CPose3D& p) {
        return std::abs(p.pitch()) + std::abs(p.roll()) > 1e-9;
    };
    if (std::any_of(lb.begin(), lb.end(), tilted) || std::any_of(q.begin(), q.end(), tilted))
        return std::nullopt;
    Eigen::MatrixXd src(2, lb.size()), dst(2, lb.size());
    double dz = 0;
    for (std::size_t k = 0; k < lb.size(); ++k) {
        src.col(static_cast<Eigen::Index>(k)) = Eigen::Vector2d(lb[k].x(), lb[k].y());
        dst.col(static_cast<Eigen::Index>(k)) = Eigen::Vector2d(q[k].x(), q[k].y());
        dz += q[k].z() - lb[k].z();
    }
    const auto n = static_cast<double>(lb.size());
    const Eigen::MatrixXd centred = src.colwise() - src.rowwise().mean();
    if (!(centred.norm() > 1e-6)) return std::nullopt;
    const Eigen::MatrixXd M = Eigen::umeyama(src, dst, false);
    const CPose3D T(M(0, 2), M(1, 2), dz / n, std::atan2(M(1, 0), M(0, 0)), 0, 0);
    double st = 0, sr = 0;
    for (std::size_t k = 0; k < lb.size(); ++k) {
        const CPose3D d = (T + lb[k]) - q[k];
        st += d.translation().sqrNorm();
        sr += std::pow(rotationAngle(d), 2);
    }
    return std::pair{std::sqrt(st / n), std::sqrt(sr / n)};
}

}  // namespace

MergeMetrics evaluateMerge(const std::vector<RobotEstimate>& robots,
                           const std::vector<RobotTruth>& truth,
                           const std::vector<MergedEdge>& edges,
                           bool narrow_fov,
                           const EvalParams& params) {
    if (robots.size() != truth.size())
        throw std::invalid_argument("evaluateMerge: " + std::to_string(robots.size()) +
                                    " robots merged but " + std::to_string(truth.size()) +
                                    " in the truth");
    const std::size_t n = robots.size();
    MergeMetrics out;

    // A robot's estimated global pose at time t.
    const auto globalAt = [&](std::size_t r, double t) -> std::optional<CPose3D> {
        const auto& R = robots[r];
        if (!R.T_global_map) return std::nullopt;
        if (R.T_global_sensor) return R.T_global_sensor->interpolate(t, 1.0);
        if (const auto p = R.T_map_sensor.interpolate(t, 1.0)) return *R.T_global_map + *p;
        return std::nullopt;
    };
    // Per robot and keyframe: the true and the estimated global pose.
    std::vector<std::vector<std::optional<CPose3D>>> gt(n), est(n), loc(n);
    for (std::size_t r = 0; r < n; ++r) {
        const auto& R = robots[r];
        for (const double t : R.keyframe_times) {
            gt[r].push_back(truePoseAt(truth[r], R.T_map_sensor, t, params));
            loc[r].push_back(R.T_map_sensor.interpolate(t, 1.0));
            est[r].push_back(globalAt(r, t));
        }
    }
    const auto overlap = [&](const CPose3D& x, const CPose3D& y) {
        return isTrueOverlap(x, y, narrow_fov, params);
    };
    const auto firstPose =
        [&](std::size_t r, bool last) -> std::pair<std::optional<CPose3D>, std::optional<CPose3D>> {
        const auto& R = robots[r];
        if (R.T_map_sensor.empty()) return {};
        const auto& s = last ? R.T_map_sensor[R.T_map_sensor.size() - 1] : R.T_map_sensor[0];
        return {globalAt(r, s.t), truePoseAt(truth[r], R.T_map_sensor, s.t, params)};
    };

    // Robot pairs.
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b) {
            PairMergeMetrics pm;
            pm.a = static_cast<int>(a);
            pm.b = static_cast<int>(b);
            pm.merged = robots[a].T_global_map && robots[b].T_global_map;
            for (const auto& e : edges)
                pm.edge |= (e.a == pm.a && e.b == pm.b) || (e.a == pm.b && e.b == pm.a);
            double se_t = 0, se_r = 0, se_h = 0, se_v = 0, se_yaw = 0, se_tilt = 0, sum_yaw = 0;
            std::size_t count = 0;
            // The rigid bound: per true overlap, B's keyframe in its map and A's map pose with
            // the true relative pose.
            std::vector<CPose3D> bound_lb, bound_q;
            // Per scored true overlap: its keyframes and its error.
            struct Scored {
                std::size_t i, j;
                CPose3D d;
            };
            std::vector<Scored> scored;
            for (std::size_t i = 0; i < gt[a].size(); ++i) {
                if (!gt[a][i]) continue;
                for (std::size_t j = 0; j < gt[b].size(); ++j) {
                    if (!gt[b][j] || !overlap(*gt[a][i], *gt[b][j])) continue;
                    ++pm.true_overlaps;
                    if (loc[a][i] && loc[b][j]) {
                        bound_lb.push_back(*loc[b][j]);
                        bound_q.push_back(*loc[a][i] + (*gt[b][j] - *gt[a][i]));
                    }
                    if (!est[a][i] || !est[b][j]) continue;
                    const CPose3D rel_true = *gt[b][j] - *gt[a][i];
                    const CPose3D rel_est = *est[b][j] - *est[a][i];
                    const CPose3D d = rel_est - rel_true;
                    se_t += d.translation().sqrNorm();
                    se_r += std::pow(rotationAngle(d), 2);
                    se_h += d.x() * d.x() + d.y() * d.y();
                    se_v += d.z() * d.z();
                    se_yaw += d.yaw() * d.yaw();
                    sum_yaw += d.yaw();
                    se_tilt += std::pow(rotationAngle(CPose3D(0, 0, 0, -d.yaw(), 0, 0) + d), 2);
                    ++count;
                    scored.push_back({i, j, d});
                }
            }
            if (count) {
                pm.translation_error_m = std::sqrt(se_t / static_cast<double>(count));
                const double c = static_cast<double>(count);
                pm.rotation_error_deg = std::sqrt(se_r / c) * 180 / M_PI;
                pm.horizontal_error_m = std::sqrt(se_h / c);
                pm.vertical_error_m = std::sqrt(se_v / c);
                pm.yaw_error_deg = std::sqrt(se_yaw / c) * 180 / M_PI;
                pm.yaw_bias_deg = sum_yaw / c * 180 / M_PI;
                pm.tilt_error_deg = std::sqrt(se_tilt / c) * 180 / M_PI;
            }
            if (const auto bound = rigidBound(bound_lb, bound_q)) {
                pm.rigid_bound_valid = true;
                pm.rigid_bound_translation_m = bound->first;
                pm.rigid_bound_rotation_deg = bound->second * 180 / M_PI;
            }
            if (pm.merged) {
                const auto [ea, ga] = firstPose(a, false);
                const auto [eb, gb] = firstPose(b, false);
                if (ea && ga && eb && gb) {
                    const CPose3D d = (*eb - *ea) - (*gb - *ga);
                    pm.origin_error_m = d.translation().norm();
                    pm.origin_error_deg = rotationAngle(d) * 180 / M_PI;
                }
            }
            for (const auto& e : edges) {
                if (!((e.a == pm.a && e.b == pm.b) || (e.a == pm.b && e.b == pm.a))) continue;
                const bool fwd = e.a == pm.a;
                const double ta = fwd ? e.t_a : e.t_b, tb = fwd ? e.t_b : e.t_a;
                const auto ga = truePoseAt(truth[a], robots[a].T_map_sensor, ta, params);
                const auto gb = truePoseAt(truth[b], robots[b].T_map_sensor, tb, params);
                const auto ea = globalAt(a, ta);
                const auto eb = globalAt(b, tb);
                if (!ga || !gb || !ea || !eb || !pm.merged) continue;
                const CPose3D d = (*eb - *ea) - (*gb - *ga);
                pm.merge_pair_valid = true;
                pm.merge_pair_error_m = d.translation().norm();
                pm.merge_pair_error_deg = rotationAngle(d) * 180 / M_PI;
            }
            // No true pose at the edge's own pair (sparse truth): the true overlap nearest to it
            // in time stands for it (an ACES split merged 45 m / 177 deg wrong, its pair without
            // truth, was not counted false).
            if (pm.edge && pm.merged && !pm.merge_pair_valid && !scored.empty()) {
                for (const auto& e : edges) {
                    if (!((e.a == pm.a && e.b == pm.b) || (e.a == pm.b && e.b == pm.a))) continue;
                    const bool fwd = e.a == pm.a;
                    const double ta = fwd ? e.t_a : e.t_b, tb = fwd ? e.t_b : e.t_a;
                    const auto gap = [&](const Scored& x) {
                        return std::abs(robots[a].keyframe_times[x.i] - ta) +
                               std::abs(robots[b].keyframe_times[x.j] - tb);
                    };
                    const auto& near = *std::min_element(
                        scored.begin(), scored.end(), [&](const Scored& x, const Scored& y) {
                            return gap(x) < gap(y);
                        });
                    pm.merge_pair_valid = true;
                    pm.merge_pair_at_nearest_overlap = true;
                    pm.merge_pair_error_m = near.d.translation().norm();
                    pm.merge_pair_error_deg = rotationAngle(near.d) * 180 / M_PI;
                }
            }
            if (pm.edge)
                pm.false_merge =
                    pm.true_overlaps == 0 ||
                    (pm.merge_pair_valid &&
                     (pm.merge_pair_error_m > params.false_merge_translation ||
                      pm.merge_pair_error_deg * M_PI / 180 > params.false_merge_rotation));
            out.false_merges += pm.false_merge;
            out.missed_merges += pm.true_overlaps > 0 && !pm.merged;
            out.pairs.push_back(pm);
        }

    // Table 12: robot 0's start to the last robot's end.
    {
        const auto [es, gs] = firstPose(0, false);
        const auto [ee, ge] = firstPose(n - 1, true);
        if (es && gs && ee && ge) {
            out.end_point_valid = true;
            out.end_point_error_m = (*ee - *es).translation().distanceTo((*ge - *gs).translation());
        }
        // The chain's true path.
        double t_enter = robots[0].T_map_sensor.empty() ? 0 : robots[0].T_map_sensor[0].t;
        for (std::size_t r = 0; r < n; ++r) {
            const auto& tr = robots[r].T_map_sensor;
            if (tr.empty()) continue;
            double t_leave = tr[tr.size() - 1].t;
            std::optional<double> next_enter;
            if (r + 1 < n)
                for (const auto& e : edges) {
                    if (e.a == static_cast<int>(r) && e.b == static_cast<int>(r + 1)) {
                        t_leave = e.t_a;
                        next_enter = e.t_b;
                    } else if (e.b == static_cast<int>(r) && e.a == static_cast<int>(r + 1)) {
                        t_leave = e.t_b;
                        next_enter = e.t_a;
                    }
                }
            out.path_length_m += truePathBetween(truth[r], tr, t_enter, t_leave, params);
            if (r + 1 < n)
                t_enter = next_enter.value_or(
                    robots[r + 1].T_map_sensor.empty() ? 0 : robots[r + 1].T_map_sensor[0].t);
        }
        if (out.end_point_valid && out.path_length_m > 0)
            out.relative_accuracy_pct = 100 * out.end_point_error_m / out.path_length_m;
    }

    // ATE over every merged robot's keyframes, one rigid alignment.
    std::vector<PosePair> pp;
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t k = 0; k < gt[r].size(); ++k)
            if (gt[r][k] && est[r][k])
                pp.push_back({robots[r].keyframe_times[k], *est[r][k], *gt[r][k]});
    if (pp.size() >= 3) {
        const CPose3D T = alignPositions(pp);
        double se = 0;
        for (const auto& p : pp) se += (T + p.est).translation().sqrDistanceTo(p.gt.translation());
        out.ate_rmse_m = std::sqrt(se / static_cast<double>(pp.size()));
        out.ate_poses = pp.size();
    }
    return out;
}

}  // namespace coopmap::eval
