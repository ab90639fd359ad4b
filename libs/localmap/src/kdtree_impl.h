// SPDX-License-Identifier: BSD-3-Clause
// A nanoflann kd-tree over a vector of 3D float points (private to localmap). nanoflann rather than
// MRPT's CSimplePointsMap::kdTree*: no copy into a points map and no per-query locking, which the
// 50 frames/s budget needs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

namespace coopmap::localmap::detail {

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
    struct Adaptor {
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
    using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>,
                                                     Adaptor,
                                                     3,
                                                     std::uint32_t>;
    Adaptor adaptor_;
    std::unique_ptr<Tree> tree_;
};

}  // namespace coopmap::localmap::detail
