// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/similarity/verification.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using namespace coopmap::similarity;
using coopmap::test::Segment2D;
using mrpt::poses::CPose2D;

/// A 48 m x 16 m garage: columns (0.8 m squares) every 8 m at y = +-4, closed by end walls.
std::vector<Segment2D> garage() {
    std::vector<Segment2D> w;
    const auto box = [&w](double x0, double y0, double x1, double y1) {
        w.push_back({{x0, y0}, {x1, y0}});
        w.push_back({{x1, y0}, {x1, y1}});
        w.push_back({{x1, y1}, {x0, y1}});
        w.push_back({{x0, y1}, {x0, y0}});
    };
    box(0, -8, 48, 8);
    for (double x = 8; x <= 40; x += 8) {
        box(x - 0.4, 3.6, x + 0.4, 4.4);
        box(x - 0.4, -4.4, x + 0.4, -3.6);
    }
    return w;
}

/// Keyframes every 1 m along y = 0, facing +x, from x0 to x1; `points` within the descriptors'
/// 10 m window, `context_points` (if asked) within 30 m; map frame = the first pose.
std::vector<KeyframeDescriptor> drive(double x0, double x1, bool context, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<KeyframeDescriptor> out;
    const CPose2D start(x0, 0, 0);
    for (double x = x0; x <= x1 + 1e-9; x += 1.0) {
        const CPose2D pose(x, 0, 0);
        const auto scan = coopmap::test::castScan2d(garage(), pose, 0.01, rng);
        KeyframeDescriptor d;
        d.keyframe = static_cast<int>(out.size());
        for (const auto& p : scan.points()) {
            const Eigen::Vector2d q(p.x(), p.y());
            if (q.cwiseAbs().maxCoeff() <= 10) d.points.push_back(q);
            if (context && q.cwiseAbs().maxCoeff() <= 30) d.context_points.push_back(q);
        }
        d.T_map_sensor = pose - start;
        out.push_back(std::move(d));
    }
    return out;
}

// Robot A drives x = 4..28, robot B x = 20..44 (maps: their first poses). With B's map one bay
// (8 m) off, every keyframe still sees columns where the other's are: only the end walls, seen
// from farther than a keyframe's window, contradict it.
TEST(ConflictCheck, AOneBayShiftInAGarageLosesToTheTruthWithTheWideView) {
    const auto a = drive(4, 28, true, 1), b = drive(20, 44, true, 2);
    const CPose2D T_true(16, 0, 0);  // B's map (x = 20) in A's (x = 4)
    const CPose2D T_shift(8, 0, 0);  // one bay short
    // The pair of keyframes at x = 24 (A's 20th, B's 4th) and its shifted twin.
    ConflictCheck check(a, b, 10, 0.2, 0.3);
    const double truth = check(20, 4, T_true), shift = check(12, 4, T_shift);
    EXPECT_LT(truth, 0.02);
    EXPECT_GT(shift, 0.1);
    EXPECT_DOUBLE_EQ(truth, freeSpaceConflict(a, 20, b, 4, 10, T_true, 0.2, 0.3));
}

TEST(ConflictCheck, TheKeyframesOwnWindowCannotTellTheShift) {
    // The same garage with only the 10 m window: B's east wall under the shift lands where A
    // never looked, so the shift is nearly as consistent as the truth.
    const auto a = drive(4, 28, false, 1), b = drive(20, 44, false, 2);
    ConflictCheck check(a, b, 10, 0.2, 0.3);
    EXPECT_LT(check(20, 4, CPose2D(16, 0, 0)), 0.02);
    EXPECT_LT(check(12, 4, CPose2D(8, 0, 0)), 0.1);
}

TEST(ConflictCheck, IsZeroForEmptySequences) {
    ConflictCheck check({}, {}, 10, 0.2, 0.3);
    EXPECT_EQ(check(0, 0, CPose2D()), 0.0);
}

}  // namespace
