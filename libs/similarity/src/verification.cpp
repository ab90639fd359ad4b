// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/verification.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>

namespace coopmap::similarity {
using mrpt::poses::CPose2D;

namespace {

std::pair<std::size_t, std::size_t> window(std::size_t centre, std::size_t size, int radius) {
    const auto r = static_cast<std::size_t>(std::max(0, radius));
    return {centre >= r ? centre - r : 0, std::min(size - 1, centre + r)};
}

}  // namespace

/// A's view in a grid: free (rays) and occupied (points) counts per cell.
class ViewGrid {
public:
    ViewGrid(std::span<const KeyframeDescriptor> seq, std::size_t lo, std::size_t hi, double cell)
        : cell_(cell) {
        Eigen::Vector2d mn(1e18, 1e18), mx(-1e18, -1e18);
        for (std::size_t k = lo; k <= hi; ++k) {
            if (!seq[k].T_map_sensor) continue;
            for (const auto& p : viewPoints(seq[k])) {
                const auto q =
                    seq[k].T_map_sensor->composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
                mn = mn.cwiseMin(Eigen::Vector2d(q.x, q.y));
                mx = mx.cwiseMax(Eigen::Vector2d(q.x, q.y));
            }
            mn = mn.cwiseMin(Eigen::Vector2d(seq[k].T_map_sensor->x(), seq[k].T_map_sensor->y()));
            mx = mx.cwiseMax(Eigen::Vector2d(seq[k].T_map_sensor->x(), seq[k].T_map_sensor->y()));
        }
        if (!(mx.x() >= mn.x())) return;
        // At most 2000 x 2000 cells: coarser cells for very large views.
        cell_ = std::max(cell_, std::max(mx.x() - mn.x(), mx.y() - mn.y()) / 2000.0);
        origin_ = mn - Eigen::Vector2d(cell_, cell_);
        w_ = static_cast<int>((mx.x() - mn.x()) / cell_) + 3;
        h_ = static_cast<int>((mx.y() - mn.y()) / cell_) + 3;
        free_.assign(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_), 0);
        occ_.assign(free_.size(), 0);
        for (std::size_t k = lo; k <= hi; ++k) {
            if (!seq[k].T_map_sensor) continue;
            const auto& T = *seq[k].T_map_sensor;
            // In grid units (one cell = 1): the rays start inside the grid and end in it.
            const Eigen::Vector2d s = (Eigen::Vector2d(T.x(), T.y()) - origin_) / cell_;
            const double c0 = std::cos(T.phi()), s0 = std::sin(T.phi());
            for (const auto& p : viewPoints(seq[k])) {
                const Eigen::Vector2d e(s.x() + (c0 * p.x() - s0 * p.y()) / cell_,
                                        s.y() + (s0 * p.x() + c0 * p.y()) / cell_);
                const double len = (e - s).norm();
                // Free up to one cell short of the return, one sample per cell length; the
                // return's cell is occupied.
                const int steps = static_cast<int>(len - 1.0);
                const Eigen::Vector2d d = (e - s) / len;
                int last = -1;
                for (int i = 0; i < steps; ++i) {
                    const int c = cellOf(s.x() + d.x() * i, s.y() + d.y() * i);
                    if (c != last && c >= 0 && free_[static_cast<std::size_t>(c)] < 65535)
                        ++free_[static_cast<std::size_t>(c)];
                    last = c;
                }
                if (const int c = cellOf(e.x(), e.y()); c >= 0)
                    occ_[static_cast<std::size_t>(c)] = 1;
            }
        }
    }
    /// -1 outside, else the cell index.
    [[nodiscard]] int index(const Eigen::Vector2d& p) const {
        return cellOf((p.x() - origin_.x()) / cell_, (p.y() - origin_.y()) / cell_);
    }
    /// The cell of grid coordinates (gx, gy) (map coordinates less the origin, in cells).
    [[nodiscard]] int cellOf(double gx, double gy) const {
        if (!(gx >= 0 && gy >= 0)) return -1;
        const int x = static_cast<int>(gx), y = static_cast<int>(gy);
        return x >= w_ || y >= h_ ? -1 : y * w_ + x;
    }
    /// 0 unobserved, 1 consistent (occupied near or seen once), 2 in A's free space.
    [[nodiscard]] int classify(const Eigen::Vector2d& p, double margin) const {
        const int c = index(p);
        if (c < 0) return 0;
        const int r = static_cast<int>(std::ceil(margin / cell_));
        const int cx = c % w_, cy = c / w_;
        for (int y = std::max(0, cy - r); y <= std::min(h_ - 1, cy + r); ++y)
            for (int x = std::max(0, cx - r); x <= std::min(w_ - 1, cx + r); ++x)
                if (occ_[static_cast<std::size_t>(y * w_ + x)]) return 1;
        const auto f = free_[static_cast<std::size_t>(c)];
        return f >= 2 ? 2 : (f == 1 ? 1 : 0);
    }

private:
    double cell_;
    Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
    int w_ = 0, h_ = 0;
    std::vector<std::uint16_t> free_;
    std::vector<std::uint8_t> occ_;
};

namespace {

double oneWayConflict(const ViewGrid& grid,
                      std::span<const KeyframeDescriptor> b,
                      std::size_t centre_b,
                      int radius,
                      const CPose2D& T_mapa_mapb,
                      double margin) {
    const auto [b_lo, b_hi] = window(centre_b, b.size(), radius);
    std::size_t observed = 0, conflicts = 0;
    for (std::size_t k = b_lo; k <= b_hi; ++k) {
        if (!b[k].T_map_sensor) continue;
        const CPose2D T = T_mapa_mapb + *b[k].T_map_sensor;
        for (const auto& p : viewPoints(b[k])) {
            const auto q = T.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            const int c = grid.classify(Eigen::Vector2d(q.x, q.y), margin);
            observed += c > 0;
            conflicts += c == 2;
        }
    }
    return observed ? static_cast<double>(conflicts) / static_cast<double>(observed) : 0.0;
}

}  // namespace

const std::vector<Eigen::Vector2d>& viewPoints(const KeyframeDescriptor& d) {
    return d.context_points.empty() ? d.points : d.context_points;
}

ConflictCheck::ConflictCheck(std::span<const KeyframeDescriptor> a,
                             std::span<const KeyframeDescriptor> b,
                             int radius,
                             double cell,
                             double margin)
    : a_(a), b_(b), radius_(radius), cell_(cell), margin_(margin) {}

ConflictCheck::~ConflictCheck() = default;

const ViewGrid& ConflictCheck::grid(bool of_a, std::size_t centre) {
    auto& g = (of_a ? grids_a_ : grids_b_)[centre];
    if (!g) {
        const auto seq = of_a ? a_ : b_;
        const auto [lo, hi] = window(centre, seq.size(), radius_);
        g = std::make_unique<ViewGrid>(seq, lo, hi, cell_);
    }
    return *g;
}

double ConflictCheck::operator()(std::size_t i,
                                 std::size_t j,
                                 const CPose2D& T_mapa_mapb,
                                 double stop_above) {
    if (a_.empty() || b_.empty()) return 0.0;
    const double b_in_a = oneWayConflict(grid(true, i), b_, j, radius_, T_mapa_mapb, margin_);
    if (b_in_a > stop_above) return b_in_a;
    return std::max(b_in_a, oneWayConflict(grid(false, j), a_, i, radius_, -T_mapa_mapb, margin_));
}

double freeSpaceConflict(std::span<const KeyframeDescriptor> a,
                         std::size_t centre_a,
                         std::span<const KeyframeDescriptor> b,
                         std::size_t centre_b,
                         int radius,
                         const CPose2D& T_mapa_mapb,
                         double cell,
                         double margin) {
    return ConflictCheck(a, b, radius, cell, margin)(centre_a, centre_b, T_mapa_mapb);
}

}  // namespace coopmap::similarity
