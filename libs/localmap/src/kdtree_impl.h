// SPDX-License-Identifier: BSD-3-Clause
// nanoflann kd-trees over 3D float points (private to localmap). nanoflann rather than MRPT's
// CSimplePointsMap::kdTree*: no copy into a points map and no per-query locking, which the
// 50 frames/s budget needs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

namespace coopmap::localmap::detail {

/// nanoflann's view of a point vector (shared by the trees below).
struct PointsAdaptor {
    std::vector<Eigen::Vector3f> pts;
    [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts.size(); }
    [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const {
        return pts[i][static_cast<Eigen::Index>(d)];
    }
    template <class B>
    bool kdtree_get_bbox(B&) const {
        return false;
    }
};
using PointsTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                        PointsAdaptor,
                                        3,
                                        std::uint32_t>;

/// A kd-tree over its own copy of the points.
class PointIndex {
public:
    explicit PointIndex(std::vector<Eigen::Vector3f> pts) : adaptor_{std::move(pts)} {
        tree_ = std::make_unique<Tree>(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    }
    PointIndex(const PointIndex&) = delete;
    PointIndex& operator=(const PointIndex&) = delete;

    /// Up to k nearest neighbours; returns how many were found.
    std::size_t knn(const Eigen::Vector3f& q, std::size_t k, std::uint32_t* idx, float* d2) const {
        if (adaptor_.pts.empty()) return 0;
        return tree_->knnSearch(q.data(), k, idx, d2);
    }
    [[nodiscard]] const Eigen::Vector3f& operator[](std::size_t i) const { return adaptor_.pts[i]; }
    [[nodiscard]] std::size_t size() const { return adaptor_.pts.size(); }

private:
    using Adaptor = PointsAdaptor;
    using Tree = PointsTree;
    Adaptor adaptor_;
    std::unique_ptr<Tree> tree_;
};

/// A kd-tree over a subset (`ids`) of an external point vector, searched on a copy of their
/// coordinates taken at the build: the points may move a little afterwards (voxel centroids
/// taking more samples), so a moved point can be missed in favour of one up to its displacement
/// farther, harmless for neighbourhoods of a few centimetres' accuracy. Callers read the current
/// coordinates by id.
class IdIndex {
public:
    IdIndex(const std::vector<Eigen::Vector3f>& pts, std::vector<std::uint32_t> ids)
        : ids_(std::move(ids)) {
        adaptor_.pts.reserve(ids_.size());
        for (auto i : ids_) adaptor_.pts.push_back(pts[i]);
        tree_ = std::make_unique<Tree>(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    }
    IdIndex(const IdIndex&) = delete;
    IdIndex& operator=(const IdIndex&) = delete;

    /// Up to k nearest neighbours as ids of the external vector; returns how many were found.
    std::size_t knn(const Eigen::Vector3f& q, std::size_t k, std::uint32_t* idx, float* d2) const {
        if (ids_.empty()) return 0;
        const std::size_t n = tree_->knnSearch(q.data(), k, idx, d2);
        for (std::size_t i = 0; i < n; ++i) idx[i] = ids_[idx[i]];
        return n;
    }
    [[nodiscard]] std::size_t size() const { return ids_.size(); }

private:
    using Adaptor = PointsAdaptor;
    using Tree = PointsTree;
    std::vector<std::uint32_t> ids_;
    Adaptor adaptor_;
    std::unique_ptr<Tree> tree_;
};

}  // namespace coopmap::localmap::detail
