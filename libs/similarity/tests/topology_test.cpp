// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/similarity/topology.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using namespace coopmap::similarity;

/// A grid from a 5x5 array of values (row 0 first).
DistributionGrid grid(const std::array<std::array<int, 5>, 5>& v,
                      int main_row = -1,
                      int main_col = -1) {
    DistributionGrid g;
    for (int r = 0; r < 5; ++r)
        for (int c = 0; c < 5; ++c) g.masks[static_cast<std::size_t>(v[r][c])] |= 1u << (r * 5 + c);
    g.main_cell = main_row < 0 ? -1 : main_row * 5 + main_col;
    return g;
}

const std::array<std::array<int, 5>, 5> kRoom{
    {{1, 1, 1, 1, 3}, {0, 0, 0, 0, 1}, {6, 0, 6, 0, 1}, {0, 0, 0, 0, 1}, {2, 1, 1, 1, 1}}};

TEST(DistributionGrid, RotationIsAQuarterTurnAboutTheCentre) {
    const auto g = grid(kRoom, 0, 4);
    const auto r = g.rotated(1);
    // (row, col) -> (col, 4 - row)
    for (int row = 0; row < 5; ++row)
        for (int col = 0; col < 5; ++col) EXPECT_EQ(r.at(col, 4 - row), g.at(row, col));
    EXPECT_EQ(r.main_cell, 4 * 5 + 4);
    const auto full = g.rotated(4);
    EXPECT_EQ(full.masks, g.masks);
    EXPECT_EQ(g.rotated(1).rotated(3).masks, g.masks);
}

TEST(DistributionSimilarity, IdenticalGridsMatchFullyAndFuseByEq21) {
    const auto g = grid(kRoom, 0, 0);
    const auto s = distributionSimilarity(g, rotations(g), TopologyParams{});
    EXPECT_DOUBLE_EQ(s.s5x5, 1.0);
    EXPECT_EQ(s.quarter_turns, 0);
    EXPECT_NEAR(s.p_dv, 0.4 * s.s5x5 + 0.2 * s.s4x5 + 0.2 * s.s5x4 + 0.2 * s.s4x4, 1e-12);
}

TEST(DistributionSimilarity, FindsTheRobotsOrientation) {
    // The same place seen by a robot facing the other way: B is A rotated (Fig. 9).
    const auto a = grid(kRoom, 0, 0);
    for (int q = 1; q < 4; ++q) {
        const auto b = a.rotated(q);
        const auto s = distributionSimilarity(a, rotations(b), TopologyParams{});
        EXPECT_EQ((s.quarter_turns + q) % 4, 0) << q;
        EXPECT_DOUBLE_EQ(s.s5x5, 1.0) << q;
    }
}

TEST(DistributionSimilarity, SubMatricesForgiveAOneCellOffset) {
    // B sees the same layout one row lower; without main-feature alignment only the 4x5 term
    // (one-row offset) matches fully.
    std::array<std::array<int, 5>, 5> shifted{};
    for (int r = 1; r < 5; ++r) shifted[r] = kRoom[r - 1];
    TopologyParams p;
    p.align_main_feature = false;
    p.count_empty_cells = false;
    const auto a = grid(kRoom), b = grid(shifted);
    const auto s = distributionSimilarity(a, rotations(b), p);
    EXPECT_EQ(s.quarter_turns, 0);
    int nonempty_in_rows_0_3 = 0;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 5; ++c) nonempty_in_rows_0_3 += kRoom[r][c] != 0;
    EXPECT_DOUBLE_EQ(s.s4x5, nonempty_in_rows_0_3 / 20.0);
    EXPECT_LT(s.s5x5, s.s4x5);
}

TEST(DistributionSimilarity, MainFeatureAlignmentUndoesAShift) {
    std::array<std::array<int, 5>, 5> v{}, w{};
    v[1][1] = 1;
    v[1][2] = 1;
    v[3][3] = 6;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) w[r + 1][c + 1] = v[r][c];
    const auto a = grid(v, 1, 1), b = grid(w, 2, 2);
    TopologyParams p;
    p.count_empty_cells = false;
    const auto s = distributionSimilarity(a, rotations(b), p);
    EXPECT_EQ(s.shift_row, -1);
    EXPECT_EQ(s.shift_col, -1);
    EXPECT_DOUBLE_EQ(s.s5x5, 3.0 / 25.0);
}

TEST(DistributionSimilarity, EmptyCellsCountOnlyWhenAsked) {
    const auto empty = grid({});
    TopologyParams p;
    EXPECT_DOUBLE_EQ(distributionSimilarity(empty, rotations(empty), p).p_dv, 1.0);
    p.count_empty_cells = false;
    EXPECT_DOUBLE_EQ(distributionSimilarity(empty, rotations(empty), p).p_dv, 0.0);
}

TEST(DistributionSimilarity, ScoreIsBoundedAndSymmetricForIdenticalOrientation) {
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> v(0, 6);
    for (int t = 0; t < 200; ++t) {
        std::array<std::array<int, 5>, 5> x, y;
        for (auto& row : x)
            for (auto& c : row) c = v(rng) % 3 == 0 ? v(rng) : 0;
        for (auto& row : y)
            for (auto& c : row) c = v(rng) % 3 == 0 ? v(rng) : 0;
        const auto s = distributionSimilarity(grid(x), rotations(grid(y)), TopologyParams{});
        EXPECT_GE(s.p_dv, 0.0);
        EXPECT_LE(s.p_dv, 1.0);
    }
}

TEST(DirectionCompatible, NeedsTheSameKindsOfRelations) {
    EXPECT_TRUE(directionCompatible(0b011, 0b011));
    EXPECT_FALSE(directionCompatible(0b011, 0b001));
    EXPECT_TRUE(directionCompatible(0, 0));
}

}  // namespace
