// SPDX-License-Identifier: BSD-3-Clause
// LeGO-LOAM preprocessing and feature extraction of one VLP-16 turn (paper Sec. III-A, eq. 1-3):
// range image, ground labelling, range-image segmentation, smoothness, edge and planar sets.
#pragma once

#include <coopmap/core/lidar_frame.h>
#include <coopmap/localmap/params.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace coopmap::localmap {

/// Labels of a range-image cell.
inline constexpr std::int32_t kEmptyCell = -1;   ///< no return
inline constexpr std::int32_t kGroundCell = -2;  ///< ground (eq. 2)
inline constexpr std::int32_t kNoiseCell = -3;   ///< segment under min_segment_points
inline constexpr std::int32_t kUnlabelled = 0;   ///< valid, not yet segmented; > 0: segment id

/// The rows x cols array I_S (eq. 1): row = ring, column = azimuth bin (clockwise from +x, as the
/// head turns). Each cell holds at most one point (the nearest of those falling in it).
struct RangeImage {
    int rows = 0, cols = 0;
    std::vector<float> range;         ///< [m] per cell, 0 if empty
    std::vector<std::int32_t> point;  ///< index into LidarFrame::points, -1 if empty
    std::vector<std::int32_t> label;  ///< kEmptyCell, kGroundCell, kNoiseCell or segment id > 0

    [[nodiscard]] std::size_t cell(int row, int col) const {
        return static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
               static_cast<std::size_t>(col);
    }
};

/// Projects a turn into the range image; returns closer than min_range are dropped.
[[nodiscard]] RangeImage projectToRangeImage(const core::LidarFrame& frame,
                                             const OdometryParams& params);
/// Marks as ground the vertically adjacent pairs of the lowest `ground_rings` rings whose pitch
/// (eq. 2) is under ground_max_pitch.
[[nodiscard]] RangeImage labelGround(RangeImage image,
                                     const core::LidarFrame& frame,
                                     const OdometryParams& params);
/// Range-image BFS (LeGO-LOAM's angle criterion, segment_theta) of the non-ground cells; segments
/// under min_segment_points become kNoiseCell. Returns the number of kept segments too.
[[nodiscard]] RangeImage segmentRangeImage(RangeImage image,
                                           const OdometryParams& params,
                                           int* num_segments = nullptr);

/// Feature points with their time offsets (for deskewing) and rings.
struct FeatureCloud {
    std::vector<Eigen::Vector3f> points;  ///< [m] sensor frame
    std::vector<float> times;             ///< [s] offset from the frame timestamp
    std::vector<std::uint16_t> rings;     ///< laser of each point (LidarPoint::ring)

    void add(const core::LidarPoint& p) {
        points.emplace_back(p.x, p.y, p.z);
        times.push_back(p.time);
        rings.push_back(p.ring);
    }
    [[nodiscard]] std::size_t size() const { return points.size(); }
    [[nodiscard]] bool empty() const { return points.empty(); }
};

/// The four feature sets of the paper (F_e in f_e, F_p in f_p) plus the ground part of f_p.
struct FrameFeatures {
    FeatureCloud sharp_edges;    ///< F_e: the sharpest non-ground points per ring and sector
    FeatureCloud edges;          ///< f_e: edge candidates (non-ground, C > edge_threshold)
    FeatureCloud flat_ground;    ///< F_p: the flattest ground points per ring and sector
    FeatureCloud planar;         ///< f_p: C < surf_threshold (ground and segments), voxelised
    FeatureCloud planar_ground;  ///< the ground points of f_p, not voxelised (plane blocks, step 1)
    /// [rad] the widest span of azimuth without a return on any ring (2 pi: no returns); a
    /// partial turn leaves the rest of the revolution empty
    double azimuth_gap = 0;
    std::size_t ground_points = 0;     ///< cells labelled ground
    std::size_t segmented_points = 0;  ///< cells in kept segments
    int segments = 0;
};

/// Smoothness C (eq. 3) of every kept cell (ground or segment) along its ring, over the 5 kept
/// neighbours on each side; -1 where undefined (empty, noise, ring ends). signed_sum: the sum
/// of the differences is taken before its absolute value (LOAM), not of their absolute values.
[[nodiscard]] std::vector<float> smoothness(const RangeImage& image, bool signed_sum = false);

/// One point per voxel of size voxel [m]: the point nearest the centroid of the voxel's points,
/// so the choice does not depend on the order of the points. Voxels in first-seen order.
[[nodiscard]] FeatureCloud thinToVoxels(const FeatureCloud& in, double voxel);

/// The whole chain: range image, ground, segmentation, smoothness, feature selection in
/// num_sectors sectors per ring.
[[nodiscard]] FrameFeatures extractFeatures(const core::LidarFrame& frame,
                                            const OdometryParams& params);

}  // namespace coopmap::localmap
