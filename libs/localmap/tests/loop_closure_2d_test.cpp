// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/localmap/local_map_2d.h>
#include <coopmap/localmap/loop_closure_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace {
using coopmap::localmap::LocalMapBuilder2D;
using coopmap::localmap::LoopClosure2D;
using coopmap::localmap::ScanOdometry2DParams;
using coopmap::test::Segment2D;
using mrpt::poses::CPose2D;

/// A 4 m wide corridor around a 26 m x 16 m block (centre line: the rectangle (0,0)-(30,20)),
/// with small pillars at irregular places so that each stretch is constrained along its axis.
std::vector<Segment2D> corridorLoop() {
    std::vector<Segment2D> s;
    const auto poly = [&s](std::vector<Eigen::Vector2d> v) {
        for (std::size_t i = 0; i < v.size(); ++i) s.push_back({v[i], v[(i + 1) % v.size()]});
    };
    poly({{-2, -2}, {32, -2}, {32, 22}, {-2, 22}});
    poly({{2, 2}, {28, 2}, {28, 18}, {2, 18}});
    const std::vector<Eigen::Vector2d> pillars{{5, -1.4},
                                               {12, -1.2},
                                               {21, -1.5},
                                               {31.4, 6},
                                               {31.3, 13},
                                               {25, 21.4},
                                               {14, 21.3},
                                               {6, 21.5},
                                               {-1.4, 15},
                                               {-1.3, 7}};
    for (const auto& c : pillars) {
        const double h = 0.2;
        poly({c + Eigen::Vector2d(-h, -h),
              c + Eigen::Vector2d(h, -h),
              c + Eigen::Vector2d(h, h),
              c + Eigen::Vector2d(-h, h)});
    }
    return s;
}

/// Straight legs at 0.1 m a step, turning on the spot at each corner (9 deg a step).
std::vector<CPose2D> legs(const std::vector<Eigen::Vector2d>& corners) {
    std::vector<CPose2D> p;
    double phi = std::atan2(corners[1].y() - corners[0].y(), corners[1].x() - corners[0].x());
    for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
        const Eigen::Vector2d a = corners[i], b = corners[i + 1];
        const double target = std::atan2(b.y() - a.y(), b.x() - a.x());
        const double turn = std::remainder(target - phi, 2 * M_PI);
        const int n = static_cast<int>(std::ceil(std::abs(turn) / (9 * M_PI / 180)));
        for (int k = 1; k <= n; ++k) p.emplace_back(a.x(), a.y(), phi + turn * k / n);
        phi = target;
        const double len = (b - a).norm();
        for (double t = 0; t < len; t += 0.1) {
            const Eigen::Vector2d q = a + (b - a) * (t / len);
            p.emplace_back(q.x(), q.y(), phi);
        }
    }
    return p;
}

struct LoopRun {
    double end_error = 0, max_error = 0;
    LoopClosure2D::Stats stats;
};

/// Dead reckoning with a scale error and a yaw drift per metre, fed to the loop closure at
/// every step; the estimate follows each optimisation (as the scan-to-map odometry does).
LoopRun runLoop(const std::vector<Segment2D>& world,
                const std::vector<CPose2D>& truth,
                double scale_error,
                double yaw_per_m,
                bool closure,
                ScanOdometry2DParams params = {}) {
    std::mt19937 rng(7);
    params.loop_closure = closure;
    LoopClosure2D loop(params);
    CPose2D est = truth.front();
    double path = 0;
    LoopRun r;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (i > 0) {
            const CPose2D inc = truth[i] - truth[i - 1];
            const double len = inc.norm();
            est = est + CPose2D(inc.x() * (1 + scale_error), inc.y(), inc.phi() + yaw_per_m * len);
            path += len * (1 + scale_error);
        }
        if (closure) {
            const auto scan = coopmap::test::castScan2d(world, truth[i], 0.01, rng);
            if (loop.addKeyscan(est, scan.points(), path, Eigen::Matrix3d::Identity() * 1e-4))
                est = loop.correct(est, path);
        }
        r.max_error = std::max(r.max_error, est.distanceTo(truth[i]));
    }
    r.end_error = est.distanceTo(truth.back());
    r.stats = loop.stats();
    return r;
}

TEST(LoopClosure2D, ClosingTheLoopRemovesMostOfTheDrift) {
    const auto world = corridorLoop();
    // 1.3 rounds of the 100 m loop.
    const auto truth = legs({{0, 0}, {30, 0}, {30, 20}, {0, 20}, {0, 0}, {30, 0}, {30, 10}});
    const auto before = runLoop(world, truth, 0.01, 0.05 * M_PI / 180, false);
    const auto after = runLoop(world, truth, 0.01, 0.05 * M_PI / 180, true);
    EXPECT_GT(before.end_error, 1.0);
    EXPECT_LT(after.end_error, 0.25 * before.end_error)
        << "before " << before.end_error << " after " << after.end_error;
    EXPECT_GE(after.stats.accepted, 2);
    EXPECT_GE(after.stats.optimisations, 1);
}

TEST(LoopClosure2D, AWiderClosureGateClosesAtALargerDrift) {
    // A larger drift (2 % scale, 0.1 deg/m yaw): at the first revisit (path 100 m) the estimate
    // is 3-4 m and 10 deg off (aces with jitter seed 11: 1.8 m / 2.4 deg, in a building whose
    // walls give a smaller basin), within the search radius but beyond the default 1.5 m start
    // gate of the closure ICP (loop_icp_max_distance_start), which then falls short (too few
    // inliers) at every try. Starting at 3 m it reaches it. (3 m is not the default: on the
    // Radish logs it trades aces seed 11 for intel seeds 13-14, doc/localmap.md lz2d5.)
    const auto world = corridorLoop();
    const auto truth = legs({{0, 0}, {30, 0}, {30, 20}, {0, 20}, {0, 0}, {30, 0}, {30, 10}});
    const double scale = 0.02, yaw = 0.1 * M_PI / 180;
    const auto before = runLoop(world, truth, scale, yaw, false);
    ScanOdometry2DParams gate;
    gate.loop_icp_max_distance_start = 1.5;
    const auto narrow = runLoop(world, truth, scale, yaw, true, gate);
    gate.loop_icp_max_distance_start = 3.0;
    const auto wide = runLoop(world, truth, scale, yaw, true, gate);
    std::printf(
        "drift end %.2f m; gate 1.5: end %.2f m, accepted %d; gate 3: end %.2f m, "
        "accepted %d\n",
        before.end_error,
        narrow.end_error,
        narrow.stats.accepted,
        wide.end_error,
        wide.stats.accepted);
    EXPECT_GT(before.end_error, 3.0);
    EXPECT_EQ(narrow.stats.accepted, 0);
    EXPECT_GT(narrow.end_error, 0.9 * before.end_error);
    EXPECT_LT(wide.end_error, 0.25 * before.end_error);
    EXPECT_GE(wide.stats.accepted, 2);
}

TEST(LoopClosure2D, RejectsAClosureAlongAFeaturelessCorridor) {
    // Two parallel walls 2 m apart, 200 m long: on the way back the old submap fits at any
    // offset along the axis, so an ICP "closure" there would pin an along-axis position that
    // nothing measured (the 5 % odometry error, metres by now, or any other); it must be refused.
    const std::vector<Segment2D> world{{{-100, -1}, {100, -1}}, {{-100, 1}, {100, 1}}};
    const auto truth = legs({{0, 0}, {35, 0}, {0, 0}});
    const auto before = runLoop(world, truth, 0.05, 0.0, false);
    const auto after = runLoop(world, truth, 0.05, 0.0, true);
    EXPECT_GT(after.stats.candidates, 0);
    EXPECT_EQ(after.stats.accepted, 0);
    EXPECT_EQ(after.stats.optimisations, 0);
    EXPECT_NEAR(after.end_error, before.end_error, 1e-9);
    // What refuses them is the constraint check: without it the same closures pass.
    ScanOdometry2DParams unchecked;
    unchecked.loop_min_constraint = 0;
    const auto loose = runLoop(world, truth, 0.05, 0.0, true, unchecked);
    EXPECT_GT(loose.stats.verified, 0);
}

/// RMS position and heading error of the graph's nodes against the truth (node j was taken at
/// step step_of[j]).
struct NodeErrors {
    double rms_xy = 0, rms_yaw_deg = 0;
};
NodeErrors nodeErrors(const LoopClosure2D& loop,
                      const std::vector<std::size_t>& step_of,
                      const std::vector<CPose2D>& truth) {
    NodeErrors e;
    for (std::size_t j = 0; j < loop.nodes(); ++j) {
        const auto& t = truth[step_of[j]];
        const auto& n = loop.nodePose(j);
        e.rms_xy += std::pow(n.distance2DTo(t.x(), t.y()), 2);
        e.rms_yaw_deg += std::pow(std::remainder(n.phi() - t.phi(), 2 * M_PI) * 180 / M_PI, 2);
    }
    const auto k = static_cast<double>(std::max<std::size_t>(loop.nodes(), 1));
    e.rms_xy = std::sqrt(e.rms_xy / k);
    e.rms_yaw_deg = std::sqrt(e.rms_yaw_deg / k);
    return e;
}

/// Dead reckoning with a random-walk heading error (sigma `yaw_sigma` a step plus 1 % of each
/// turn, as the scan-to-map odometry picks it up in turns) and a 1 % scale error, fed to the
/// loop closure; then the final batch pass. Returns the node errors before and after it.
struct FinalRun {
    NodeErrors online, final;
    LoopClosure2D::Stats stats;
};
FinalRun runFinal(const std::vector<Segment2D>& world,
                  const std::vector<CPose2D>& truth,
                  double yaw_sigma,
                  double scale_error,
                  ScanOdometry2DParams params = {}) {
    std::mt19937 rng(11), noise(5);
    std::normal_distribution<double> n01(0.0, 1.0);
    params.loop_closure = true;
    LoopClosure2D loop(params);
    CPose2D est = truth.front();
    double path = 0;
    std::vector<std::size_t> step_of;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (i > 0) {
            const CPose2D inc = truth[i] - truth[i - 1];
            const double len = inc.norm();
            const double dyaw = yaw_sigma * n01(noise) + 0.01 * inc.phi();
            est = est + CPose2D(inc.x() * (1 + scale_error), inc.y(), inc.phi() + dyaw);
            path += len * (1 + scale_error);
        }
        const auto scan = coopmap::test::castScan2d(world, truth[i], 0.01, rng);
        const bool optimised =
            loop.addKeyscan(est, scan.points(), path, Eigen::Matrix3d::Identity() * 1e-4);
        if (loop.nodes() > step_of.size()) step_of.push_back(i);
        if (optimised) est = loop.correct(est, path);
    }
    FinalRun r;
    r.online = nodeErrors(loop, step_of, truth);
    loop.finalPass();
    r.final = nodeErrors(loop, step_of, truth);
    r.stats = loop.stats();
    return r;
}

TEST(LoopClosure2D, TheFinalPassReducesTheHeadingErrorOfRevisits) {
    // Two and a half rounds of the pillared corridor loop with a heading random walk (0.1 deg a
    // 0.1 m step, 1 % of each turn) and 0.5 % scale error. The online closures are tried only
    // every 6 m here and each needs a second agreeing one, so they tie the map at a few places
    // (as on the Radish logs, where most tries fail the checks: aces 5-16 accepted over 323 m);
    // the final pass matches every node against every old node near it, so the revisited
    // stretches are held together along their whole length.
    const auto world = corridorLoop();
    const auto truth = legs({{0, 0},
                             {30, 0},
                             {30, 20},
                             {0, 20},
                             {0, 0},
                             {30, 0},
                             {30, 20},
                             {0, 20},
                             {0, 0},
                             {30, 0},
                             {30, 20}});
    ScanOdometry2DParams p;
    p.loop_final_rounds = 2;
    p.loop_check_every = 6.0;
    const auto r = runFinal(world, truth, 0.1 * M_PI / 180, 0.005, p);
    std::printf(
        "nodes: online %.3f m / %.3f deg rms, final pass %.3f m / %.3f deg rms; "
        "online accepted %d, final %d of %d candidates\n",
        r.online.rms_xy,
        r.online.rms_yaw_deg,
        r.final.rms_xy,
        r.final.rms_yaw_deg,
        r.stats.accepted - r.stats.final_accepted,
        r.stats.final_accepted,
        r.stats.final_candidates);
    EXPECT_GE(r.stats.final_accepted, 100);
    EXPECT_GT(r.online.rms_yaw_deg, 1.0);
    EXPECT_LT(r.final.rms_yaw_deg, 0.5 * r.online.rms_yaw_deg);
    EXPECT_LT(r.final.rms_xy, 0.4 * r.online.rms_xy);
    // Off: nothing changes.
    p.loop_final_rounds = 0;
    const auto off = runFinal(world, truth, 0.1 * M_PI / 180, 0.005, p);
    EXPECT_EQ(off.stats.final_accepted, 0);
    EXPECT_DOUBLE_EQ(off.final.rms_yaw_deg, off.online.rms_yaw_deg);
    EXPECT_DOUBLE_EQ(off.online.rms_yaw_deg, r.online.rms_yaw_deg);  // the online part is the same
}

TEST(LoopClosure2D, TheFinalPassAddsNoEdgeAlongAFeaturelessCorridor) {
    const std::vector<Segment2D> world{{{-100, -1}, {100, -1}}, {{-100, 1}, {100, 1}}};
    const auto truth = legs({{0, 0}, {35, 0}, {0, 0}});
    ScanOdometry2DParams p;
    p.loop_final_rounds = 2;
    p.loop_check_every = 6.0;
    const auto r = runFinal(world, truth, 0.0, 0.01, p);
    EXPECT_GT(r.stats.final_candidates, 0);
    EXPECT_EQ(r.stats.final_accepted, 0);
    EXPECT_DOUBLE_EQ(r.final.rms_xy, r.online.rms_xy);
}

/// The builder on generated scans with drifting wheel odometry that the scan-to-map ICP is made
/// to follow (a tight prior), so that the drift reaches the map and only the closures remove it.
struct BuilderRun {
    std::vector<double> t, path;                      // of every frame
    std::vector<std::vector<Eigen::Vector2d>> scans;  // robot-frame points of every frame
    int optimisations = 0;
    /// At the first optimisation: how far the recent scans placed at the builder's poses lie
    /// from the map memory (mean nearest-point distance), with the poses after (re-interpolated
    /// from the optimised graph) and before it; and the largest node move then.
    double map_vs_trajectory = 1e9, map_vs_old_trajectory = 0, first_move = 0;
    /// Largest difference between a node's optimised pose and its frame's trajectory pose.
    double node_vs_trajectory = 1e9;
    double end_error = 0;  // last pose against the truth
    LoopClosure2D::Stats stats;
};

/// Mean distance from each point of `a` to the nearest of `b` (brute force; small clouds).
double meanNearest(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
    double sum = 0;
    for (const auto& p : a) {
        double best = 1e18;
        for (const auto& q : b) best = std::min(best, (p - q).squaredNorm());
        sum += std::sqrt(best);
    }
    return a.empty() ? 1e9 : sum / static_cast<double>(a.size());
}

/// The scans of frames [from, to) placed at `poses` (T_map_robot of those frames), in the map
/// frame, every second point.
std::vector<Eigen::Vector2d> placeScans(const BuilderRun& r,
                                        std::size_t from,
                                        const std::vector<CPose2D>& poses) {
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < poses.size(); ++i)
        for (std::size_t k = 0; k < r.scans[from + i].size(); k += 2) {
            const auto& p = r.scans[from + i][k];
            const auto q = poses[i].composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            out.emplace_back(q.x, q.y);
        }
    return out;
}

/// T_map_robot of frames [from, to) from the builder's trajectory (sensor = robot here).
std::vector<CPose2D> trajectoryPoses(const LocalMapBuilder2D& b, std::size_t from, std::size_t to) {
    std::vector<CPose2D> out;
    for (std::size_t i = from; i < to; ++i) {
        const auto& T = b.trajectory()[i].pose;
        out.emplace_back(T.x(), T.y(), T.yaw());
    }
    return out;
}

BuilderRun runBuilder(const std::vector<Segment2D>& world,
                      const std::vector<CPose2D>& truth,
                      double scale_error,
                      double yaw_per_m,
                      bool closure) {
    ScanOdometry2DParams p;
    p.loop_closure = closure;
    p.prior_sigma_xy = 1e-4;  // the ICP follows the (drifting) odometry
    p.prior_sigma_yaw = 1e-5;
    p.constant_velocity_hypothesis = false;
    LocalMapBuilder2D b(p, coopmap::localmap::MappingParams{});
    std::mt19937 rng(3);
    CPose2D odo = truth.front();
    BuilderRun r;
    std::vector<CPose2D> nodes_before;  // node poses before the current scan
    constexpr std::size_t kRecent = 40;
    std::vector<CPose2D> recent_before;  // trajectory of the last kRecent frames, ditto
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (i > 0) {
            const CPose2D inc = truth[i] - truth[i - 1];
            const double len = inc.norm();
            odo = odo + CPose2D(inc.x() * (1 + scale_error), inc.y(), inc.phi() + yaw_per_m * len);
        }
        const double t = 0.1 * static_cast<double>(i);
        b.addOdometry({t, odo});
        auto scan = coopmap::test::castScan2d(world, truth[i], 0.01, rng);
        scan.timestamp = t;
        const auto& step = b.addScan(scan);
        r.t.push_back(t);
        r.path.push_back(step.path);
        r.scans.push_back(step.points);
        const int opt = b.loopClosure() ? b.loopClosure()->stats().optimisations : 0;
        if (opt > r.optimisations && r.optimisations == 0 && i > kRecent) {
            const auto* lc = b.loopClosure();
            for (std::size_t j = 0; j < nodes_before.size(); ++j)
                r.first_move = std::max(r.first_move, lc->nodePose(j).distanceTo(nodes_before[j]));
            // First optimisation: the map memory must sit where the re-interpolated trajectory
            // puts the recent scans (it was moved with the graph).
            const auto map = b.odometry().mapPoints();
            const std::size_t from = i - kRecent;
            r.map_vs_trajectory =
                meanNearest(placeScans(r, from, trajectoryPoses(b, from, i)), map);
            r.map_vs_old_trajectory = meanNearest(placeScans(r, from, recent_before), map);
        }
        r.optimisations = opt;
        if (i + 1 >= kRecent) recent_before = trajectoryPoses(b, i + 1 - kRecent, i + 1);
        if (const auto* lc = b.loopClosure()) {
            nodes_before.clear();
            for (std::size_t j = 0; j < lc->nodes(); ++j) nodes_before.push_back(lc->nodePose(j));
        }
    }
    if (const auto* lc = b.loopClosure()) {
        r.node_vs_trajectory = 0;
        for (std::size_t j = 0; j < lc->nodes(); ++j) {
            const auto it = std::lower_bound(r.path.begin(), r.path.end(), lc->nodePath(j));
            const auto& T = b.trajectory()[static_cast<std::size_t>(it - r.path.begin())].pose;
            const CPose2D& n = lc->nodePose(j);
            r.node_vs_trajectory =
                std::max({r.node_vs_trajectory,
                          n.distance2DTo(T.x(), T.y()),
                          std::abs(std::remainder(n.phi() - T.yaw(), 2 * M_PI))});
        }
    }
    const auto& last = b.trajectory().poses().back().pose;
    r.end_error = std::hypot(last.x() - truth.back().x(), last.y() - truth.back().y());
    if (b.loopClosure()) r.stats = b.loopClosure()->stats();
    return r;
}

TEST(LocalMapBuilder2D, AfterAClosureMapMemoryAndTrajectoryFollowTheGraph) {
    const auto world = corridorLoop();
    const auto truth = legs({{0, 0}, {30, 0}, {30, 20}, {0, 20}, {0, 0}, {30, 0}, {30, 10}});
    const auto off = runBuilder(world, truth, 0.01, 0.05 * M_PI / 180, false);
    const auto on = runBuilder(world, truth, 0.01, 0.05 * M_PI / 180, true);
    EXPECT_GT(off.end_error, 1.0);  // the tight prior lets the odometry's drift into the map
    EXPECT_LT(on.end_error, 0.3 * off.end_error)
        << "off " << off.end_error << " on " << on.end_error;
    ASSERT_GE(on.optimisations, 1);
    EXPECT_GE(on.stats.accepted, 2);
    // Frames were re-interpolated: the frame of each node is the node (sensor = robot here).
    EXPECT_LT(on.node_vs_trajectory, 1e-6);
    // The first optimisation moved the graph by decimetres: at that moment the map memory sits
    // on the recent scans placed at the corrected poses (within the scan noise and voxel), not
    // where the drifted estimate had put them.
    EXPECT_GT(on.first_move, 0.2);
    EXPECT_LT(on.map_vs_trajectory, 0.05) << "first move " << on.first_move;
    EXPECT_GT(on.map_vs_old_trajectory, 4 * on.map_vs_trajectory);
}

TEST(LocalMapBuilder2D, AFeaturelessCorridorGivesNoClosure) {
    const std::vector<Segment2D> world{{{-100, -1}, {100, -1}}, {{-100, 1}, {100, 1}}};
    const auto truth = legs({{0, 0}, {35, 0}, {0, 0}});
    const auto on = runBuilder(world, truth, 0.05, 0.0, true);
    EXPECT_GT(on.stats.candidates, 0);
    EXPECT_EQ(on.stats.accepted, 0);
    EXPECT_EQ(on.optimisations, 0);
}

}  // namespace
