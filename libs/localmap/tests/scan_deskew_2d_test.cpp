// SPDX-License-Identifier: BSD-3-Clause
// 2D scan deskew (deskewedRobotPoints): scans generated beam by beam from a moving, turning robot.
#include <coopmap/localmap/scan_odometry_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace {
using coopmap::core::ScanFrame;
using coopmap::localmap::deskewedRobotPoints;
using coopmap::test::Segment2D;
using mrpt::poses::CPose2D;

/// The robot at time tau from the stamp, for the constant twist v (robot frame).
CPose2D moved(const CPose2D& T, const Eigen::Vector3d& v, double tau) {
    const double th = v.z() * tau;
    const double s = std::abs(th) > 1e-12 ? std::sin(th) / th : 1.0;
    const double c = std::abs(th) > 1e-12 ? (1 - std::cos(th)) / th : 0.0;
    const double dx = v.x() * tau, dy = v.y() * tau;
    return T + CPose2D(s * dx - c * dy, c * dx + s * dy, th);
}

/// A scan whose beam i is taken at stamp + (i / (N - 1) - stamp_at) sweep, the robot moving
/// with v: each beam cast from the robot's pose at its own time.
ScanFrame skewedScan(const std::vector<Segment2D>& world,
                     const CPose2D& T_world_robot,
                     const Eigen::Vector3d& v,
                     double sweep,
                     double stamp_at) {
    std::mt19937 rng(1);
    ScanFrame out = coopmap::test::castScan2d(world, T_world_robot, 0.0, rng);
    const double n1 = static_cast<double>(out.ranges.size() - 1);
    for (std::size_t i = 0; i < out.ranges.size(); ++i) {
        const double tau = (static_cast<double>(i) / n1 - stamp_at) * sweep;
        const auto beam = coopmap::test::castScan2d(world, moved(T_world_robot, v, tau), 0.0, rng);
        out.ranges[i] = beam.ranges[i];
        out.valid[i] = beam.valid[i];
    }
    return out;
}

double distanceToWorld(const std::vector<Segment2D>& world, const Eigen::Vector2d& p) {
    double best = 1e9;
    for (const auto& s : world) {
        const Eigen::Vector2d d = s.b - s.a;
        const double u = std::clamp((p - s.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (s.a + u * d - p).norm());
    }
    return best;
}

/// Mean distance of the scan's points, placed at the robot's pose at the stamp, to the walls.
double meanWallDistance(const std::vector<Segment2D>& world,
                        const CPose2D& T_world_robot,
                        const std::vector<Eigen::Vector2d>& pts) {
    double sum = 0;
    for (const auto& p : pts) {
        const auto q = T_world_robot.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
        sum += distanceToWorld(world, Eigen::Vector2d(q.x, q.y));
    }
    return pts.empty() ? 1e9 : sum / static_cast<double>(pts.size());
}

}  // namespace

// 1 m/s forward while turning 60 deg/s, 27 ms sweep (1.6 deg and 2.7 cm over one scan), stamped
// at the last beam: deskewed, the points lie on the walls; as read (or deskewed for the wrong
// stamp position) they do not.
TEST(ScanDeskew2D, TurningRobot_DeskewRecoversWalls) {
    const auto world = coopmap::test::room2d();
    const CPose2D T(3.0, 4.0, 0.3);
    const Eigen::Vector3d v(1.0, 0.0, 60 * M_PI / 180);
    const double sweep = 0.027;
    const auto scan = skewedScan(world, T, v, sweep, 1.0);
    const double on = meanWallDistance(world, T, deskewedRobotPoints(scan, v, sweep, 1.0));
    const double off = meanWallDistance(world, T, deskewedRobotPoints(scan, v, 0.0, 1.0));
    const double wrong_end = meanWallDistance(world, T, deskewedRobotPoints(scan, v, sweep, 0.0));
    EXPECT_LT(on, 1e-4);
    EXPECT_GT(off, 0.02);
    EXPECT_GT(wrong_end, off);  // correcting the wrong way doubles the skew
    // A still robot: nothing moves.
    const auto still = skewedScan(world, T, Eigen::Vector3d::Zero(), sweep, 1.0);
    EXPECT_LT(
        meanWallDistance(world, T, deskewedRobotPoints(still, Eigen::Vector3d::Zero(), sweep, 1.0)),
        1e-4);
    // Stamped at the first beam: deskew with stamp_at = 0 recovers it.
    const auto first = skewedScan(world, T, v, sweep, 0.0);
    EXPECT_LT(meanWallDistance(world, T, deskewedRobotPoints(first, v, sweep, 0.0)), 1e-4);
    EXPECT_GT(meanWallDistance(world, T, deskewedRobotPoints(first, v, 0.0, 0.0)), 0.02);
}
