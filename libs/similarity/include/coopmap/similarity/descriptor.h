// SPDX-License-Identifier: BSD-3-Clause
// What the similarity stage needs of one keyframe, computed once (paper Sec. III-C).
#pragma once

#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/similarity/params.h>
#include <mrpt/poses/CPose2D.h>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace coopmap::similarity {

inline constexpr int kGridSize = 5;  ///< the distribution matrix is 5 x 5 (Fig. 8)
inline constexpr int kGridCells = kGridSize * kGridSize;
inline constexpr int kGridValues = features::kNumFeatureTypes + 1;  ///< 0 = empty, 1 + type

/// The 5x5 distribution matrix E_d as one 25-bit mask per cell value: bit (row * 5 + col) of
/// masks[v] is set when that cell holds v (0 empty, 1 + FeatureType). Row = canonical y, col = x.
struct DistributionGrid {
    std::array<std::uint32_t, kGridValues> masks{};
    int main_cell = -1;  ///< cell where the frame's largest feature has most of its points

    /// The value of cell (row, col).
    [[nodiscard]] int at(int row, int col) const;
    /// The grid rotated by `quarter_turns` x 90 deg counter-clockwise about the canonical centre.
    [[nodiscard]] DistributionGrid rotated(int quarter_turns) const;
};

/// One keyframe as the similarity stage sees it.
struct KeyframeDescriptor {
    int keyframe = 0;                                 ///< index in the robot's keyframe sequence
    std::array<int, features::kNumFeatureTypes> G{};  ///< attribute vector (eq. 13)
    unsigned relation_kinds = 0;                      ///< bit k: a Direction(k) relation exists
    DistributionGrid grid;                            ///< E_d in the canonical frame
    mrpt::poses::CPose2D T_canon_sensor;              ///< the canonical frame (posture adjustment)
    double canonical_size = 10.0;                     ///< [m] side of the canonical square
    std::vector<Eigen::Vector2d> points;  ///< 2D structure points (sensor frame) for ICP
    /// The same structure points extracted over a wider window (IcpEvalParams::context_window),
    /// for the free-space verification only; empty: `points` are used.
    std::vector<Eigen::Vector2d> context_points;
    /// Beyond the paper (DescriptorParams): the structure points of the keyframe and its
    /// neighbours that the features were fitted on, in this keyframe's sensor frame; the ICP
    /// stage aligns these (icpPoints). Empty: the single-keyframe descriptor.
    std::vector<Eigen::Vector2d> neighbourhood_points;
    /// The keyframe's (levelled) sensor pose in its robot's local map, if known: enables the
    /// submap check of the ICP stage.
    std::optional<mrpt::poses::CPose2D> T_map_sensor;
};

/// The cloud the ICP stage aligns for this keyframe: its neighbourhood points if the descriptor
/// was built on several keyframes, else its own structure points.
[[nodiscard]] inline const std::vector<Eigen::Vector2d>& icpPoints(const KeyframeDescriptor& d) {
    return d.neighbourhood_points.empty() ? d.points : d.neighbourhood_points;
}

/// Builds the distribution grid: each cell holds the type of the feature with most points in it,
/// estimated by sampling every feature's canonical geometry (its points spread evenly along it).
[[nodiscard]] DistributionGrid distributionGrid(std::span<const features::Feature> features,
                                                double canonical_size);

/// The descriptor of a keyframe from its features and the clusters they were fitted to (all the
/// kept clusters' points become the ICP cloud).
[[nodiscard]] KeyframeDescriptor describeKeyframe(int keyframe,
                                                  const features::KeyframeFeatures& kf,
                                                  std::span<const features::Cluster> clusters,
                                                  double canonical_size);

/// Replaces d's features (G, relation kinds, distribution grid, canonical frame) by `kf`'s; the
/// points and poses stay.
void setFeatures(KeyframeDescriptor& d,
                 const features::KeyframeFeatures& kf,
                 double canonical_size);

/// The structure points of the keyframes within `radius` positions of `centre` in `seq` whose
/// sensors are within `max_distance` of the centre's (all need a T_map_sensor), in the centre
/// keyframe's sensor frame, the centre's own first. Without a centre pose: its own points.
[[nodiscard]] std::vector<Eigen::Vector2d> neighbourhoodPoints(
    std::span<const KeyframeDescriptor> seq, std::size_t centre, int radius, double max_distance);

/// Beyond the paper (DescriptorParams): every descriptor of `seq` with its features fitted on its
/// neighbourhoodPoints (extracted again with `ep`: window, 2D voxels, clusters; fitted with `fp`),
/// the clusters' points as its neighbourhood_points. The points, context points and poses stay
/// the keyframe's own (submap check, verification). p.neighbours = 0: `seq` as is.
[[nodiscard]] std::vector<KeyframeDescriptor> describeNeighbourhoods(
    std::span<const KeyframeDescriptor> seq,
    const DescriptorParams& p,
    const features::ExtractionParams& ep,
    const features::FittingParams& fp);

/// The 2D points of the keyframes within `radius` positions of `centre` in `seq` (those with a
/// T_map_sensor), in the frame of the centre keyframe's sensor: the submap around a keyframe.
[[nodiscard]] std::vector<Eigen::Vector2d> submapPoints(std::span<const KeyframeDescriptor> seq,
                                                        std::size_t centre,
                                                        int radius);

/// submapPoints thinned to the centroid of each cell of `voxel` (0 = every point): the clouds
/// of the match's submap check and of the merge's submap alignments.
[[nodiscard]] std::vector<Eigen::Vector2d> thinnedSubmapPoints(
    std::span<const KeyframeDescriptor> seq, std::size_t centre, int radius, double voxel);

}  // namespace coopmap::similarity
