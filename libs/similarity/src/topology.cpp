// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/topology.h"

#include <bit>
#include <cstdlib>

namespace coopmap::similarity {
namespace {
constexpr std::uint32_t kAll = (1u << kGridCells) - 1;

/// Cells of rows [r0, r1) and columns [c0, c1).
constexpr std::uint32_t window(int r0, int r1, int c0, int c1) {
    std::uint32_t m = 0;
    for (int r = r0; r < r1; ++r)
        for (int c = c0; c < c1; ++c) m |= 1u << (r * kGridSize + c);
    return m;
}

/// The mask moved by (dr, dc) cells: bit (r, c) of the result is bit (r - dr, c - dc) of the input
/// (cells moved out of the grid are dropped).
std::uint32_t shifted(std::uint32_t m, int dr, int dc) {
    if (std::abs(dr) >= kGridSize || std::abs(dc) >= kGridSize) return 0;
    if (dc > 0) m = (m & window(0, kGridSize, 0, kGridSize - dc)) << dc;
    if (dc < 0) m = (m & window(0, kGridSize, -dc, kGridSize)) >> -dc;
    if (dr > 0) m = (m << (kGridSize * dr)) & kAll;
    if (dr < 0) m >>= kGridSize * -dr;
    return m;
}

/// Matching cells of A inside `w` against B moved by (dr, dc).
int matches(const DistributionGrid& a,
            const DistributionGrid& b,
            int dr,
            int dc,
            std::uint32_t w,
            int first_value) {
    int n = 0;
    for (int v = first_value; v < kGridValues; ++v) {
        const auto vs = static_cast<std::size_t>(v);
        n += std::popcount(a.masks[vs] & shifted(b.masks[vs], dr, dc) & w);
    }
    return n;
}

struct Corner {
    int r, c;  // offset of a 4x4 corner sub-matrix
};
constexpr std::array<Corner, 4> kCorners{{{0, 0}, {0, 1}, {1, 0}, {1, 1}}};
}  // namespace

RotatedGrids rotations(const DistributionGrid& g) {
    return {g, g.rotated(1), g.rotated(2), g.rotated(3)};
}

DistributionScore distributionSimilarity(const DistributionGrid& a,
                                         const RotatedGrids& b,
                                         const TopologyParams& p) {
    const int v0 = p.count_empty_cells ? 0 : 1;
    DistributionScore best;
    best.p_dv = -1;
    for (int q = 0; q < 4; ++q) {
        const auto& bq = b[static_cast<std::size_t>(q)];
        int sr = 0, sc = 0;
        if (p.align_main_feature && a.main_cell >= 0 && bq.main_cell >= 0) {
            sr = a.main_cell / kGridSize - bq.main_cell / kGridSize;
            sc = a.main_cell % kGridSize - bq.main_cell % kGridSize;
        }
        const double s55 = matches(a, bq, sr, sc, kAll, v0) / 25.0;
        // 4x5: A rows 0-3 against B rows 1-4, and A rows 1-4 against B rows 0-3 (eq. 18).
        const double s45 = std::max(matches(a, bq, sr - 1, sc, window(0, 4, 0, 5), v0),
                                    matches(a, bq, sr + 1, sc, window(1, 5, 0, 5), v0)) /
                           20.0;
        const double s54 = std::max(matches(a, bq, sr, sc - 1, window(0, 5, 0, 4), v0),
                                    matches(a, bq, sr, sc + 1, window(0, 5, 1, 5), v0)) /
                           20.0;
        int m44 = 0;
        for (const auto& ka : kCorners) {
            for (const auto& kb : kCorners) {
                if (ka.r == kb.r && ka.c == kb.c) continue;
                const auto w = window(ka.r, ka.r + 4, ka.c, ka.c + 4);
                m44 = std::max(m44, matches(a, bq, sr + ka.r - kb.r, sc + ka.c - kb.c, w, v0));
            }
        }
        const double s44 = m44 / 16.0;
        const double score = p.alpha * s55 + p.beta * s45 + p.gamma * s54 + p.delta * s44;
        if (score > best.p_dv) {
            best = {score, q, sr, sc, s55, s45, s54, s44};
        }
    }
    return best;
}

}  // namespace coopmap::similarity
