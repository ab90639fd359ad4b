// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/pair_merge.h"

#include <coopmap/merge/overlap_fit.h>
#include <coopmap/merge/pose_average.h>
#include <coopmap/registration/icp_2d.h>
#include <coopmap/similarity/descriptor.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFGaussian.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

namespace coopmap::merge {
using mrpt::poses::CPose2D;
using similarity::KeyframeDescriptor;
using similarity::Stage;

namespace {

CPose2D meanOf(std::span<const PairTransform> pairs) {
    std::vector<mrpt::poses::CPose3D> poses;
    std::vector<double> scores;
    for (const auto& p : pairs) {
        poses.emplace_back(p.T_mapa_mapb);
        scores.push_back(p.score);
    }
    return CPose2D(weightedMean(poses, inverseScoreWeights(scores)));
}

/// Lazily built point-to-line maps of one robot's keyframes: each keyframe's own points, and
/// with MergeParams::pair_submap_radius > 0 its submap (the keyframes that many positions on
/// either side, in its sensor frame, thinned to pair_submap_voxel) for the alignment.
class LineMaps {
public:
    LineMaps(std::span<const KeyframeDescriptor> seq, const MergeParams& params)
        : seq_(seq), radius_(params.pair_submap_radius), voxel_(params.pair_submap_voxel) {}
    /// The keyframe's own points (the ICP check scores these).
    const registration::LineMap2D& operator[](std::size_t k) {
        auto& m = maps_[k];
        if (!m) m = std::make_unique<registration::LineMap2D>(seq_[k].points);
        return *m;
    }
    /// What keyframe k is aligned with: its submap, or its own points (radius 0, no pose).
    const registration::LineMap2D& aligned(std::size_t k) {
        if (!usesSubmap(k)) return (*this)[k];
        auto& m = submaps_[k];
        if (!m)
            m = std::make_unique<registration::LineMap2D>(
                similarity::thinnedSubmapPoints(seq_, k, radius_, voxel_));
        return *m;
    }
    /// The points of keyframe k aligned as the scan (those `aligned(k)` was built from).
    const std::vector<Eigen::Vector2d>& scan(std::size_t k) {
        return usesSubmap(k) ? aligned(k).points() : seq_[k].points;
    }

private:
    bool usesSubmap(std::size_t k) const { return radius_ > 0 && seq_[k].T_map_sensor; }
    std::span<const KeyframeDescriptor> seq_;
    int radius_ = 0;
    double voxel_ = 0;
    std::map<std::size_t, std::unique_ptr<registration::LineMap2D>> maps_, submaps_;
};

/// ICP of B's keyframe j against A's keyframe i from `init` (B's sensor in A's sensor frame),
/// and the two-way score: the pair's map-to-map transform if it passes the ICP check.
std::optional<PairTransform> alignPair(std::span<const KeyframeDescriptor> a,
                                       std::span<const KeyframeDescriptor> b,
                                       std::size_t i,
                                       std::size_t j,
                                       LineMaps& maps_a,
                                       LineMaps& maps_b,
                                       const CPose2D& init,
                                       const similarity::IcpEvalParams& icp,
                                       const registration::Icp2DSettings& settings) {
    // Aligned on the submaps when MergeParams::pair_submap_radius > 0 (a single 2D scan leaves
    // a corridor's axis loose), checked on the keyframes themselves (the check's meaning and
    // threshold stay those of the match's ICP stage).
    const auto r =
        registration::alignPointToLine(maps_a.aligned(i), maps_b.scan(j), init, settings);
    const auto s =
        registration::twoWayScore(maps_a[i], maps_b[j], r.pose, icp.score_match_distance);
    if (s.matched_fraction < icp.min_matched_fraction || !(s.score < icp.accept_score))
        return std::nullopt;
    PairTransform p;
    p.a = static_cast<int>(i);
    p.b = static_cast<int>(j);
    p.score = s.score;
    p.matched_fraction = s.matched_fraction;
    p.covariance = r.covariance;
    p.T_mapa_mapb = *a[i].T_map_sensor + r.pose + (-*b[j].T_map_sensor);
    return p;
}

/// overlapFramePairs on lazily built line maps.
std::vector<PairTransform> overlapFramePairs(std::span<const KeyframeDescriptor> a,
                                             std::span<const KeyframeDescriptor> b,
                                             LineMaps& maps_a,
                                             LineMaps& maps_b,
                                             std::span<const std::optional<CPose2D>> pose_a,
                                             std::span<const std::optional<CPose2D>> pose_b,
                                             const MergeParams& params,
                                             const similarity::IcpEvalParams& icp,
                                             OverlapCounts* counts = nullptr) {
    if (pose_a.size() != a.size() || pose_b.size() != b.size())
        throw std::invalid_argument("overlapFramePairs: one pose per keyframe needed");
    std::vector<PairTransform> out;
    const auto settings = icp.settings();
    for (std::size_t j = 0; j < b.size(); ++j) {
        if (!pose_b[j] || !b[j].T_map_sensor || b[j].points.size() < 3) continue;
        const CPose2D& at = *pose_b[j];
        std::optional<std::size_t> best;
        double best_cost = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            if (!pose_a[i] || !a[i].T_map_sensor || a[i].points.size() < 3) continue;
            const double d = std::hypot(pose_a[i]->x() - at.x(), pose_a[i]->y() - at.y());
            const double dphi = std::abs(std::remainder(pose_a[i]->phi() - at.phi(), 2 * M_PI));
            if (d > params.overlap_distance || dphi > params.overlap_heading) continue;
            const double cost = d + dphi;
            if (!best || cost < best_cost) {
                best = i;
                best_cost = cost;
            }
        }
        if (!best) continue;
        if (counts) ++counts->candidates;
        const std::size_t i = *best;
        const CPose2D init = (-*pose_a[i]) + at;  // B's sensor in A's, as the poses put it
        const auto aligned = alignPair(a, b, i, j, maps_a, maps_b, init, icp, settings);
        if (!aligned) {
            if (counts) ++counts->icp_failed;
            continue;
        }
        // The ICP moved B's sensor by at most the tolerance from where the poses put it.
        const CPose2D moved = (-*a[i].T_map_sensor) + aligned->T_mapa_mapb + *b[j].T_map_sensor;
        if (std::hypot(moved.x() - init.x(), moved.y() - init.y()) > params.overlap_tolerance ||
            std::abs(std::remainder(moved.phi() - init.phi(), 2 * M_PI)) >
                params.consistency_rotation) {
            if (counts) ++counts->moved;
            continue;
        }
        out.push_back(*aligned);
    }
    return out;
}

/// The overlap fit of an accepted pair (MergeParams::overlap_fit): each B keyframe with an A
/// keyframe near it under out.T_mapa_mapb (the nearest by distance plus 1 m per radian of
/// heading, within overlap_distance and overlap_heading) is aligned by ICP from that transform;
/// the pairs that pass the ICP check and stay within overlap_tolerance / consistency_rotation
/// of T are fitted together (fitOverlap). The fit replaces the transform when it rests on at
/// least overlap_min_pairs pairs and moves the best pair's B keyframe by less than the
/// consistency tolerance from the final ICP's transform. Returns whether it did.
bool fitWholeOverlap(std::span<const KeyframeDescriptor> a,
                     std::span<const KeyframeDescriptor> b,
                     LineMaps& maps_a,
                     LineMaps& maps_b,
                     const MergeParams& params,
                     const similarity::IcpEvalParams& icp,
                     PairMerge& out,
                     const CPose2D& T) {
    out.overlap_pairs.clear();
    out.overlap_note.clear();
    out.overlap_inliers = 0;
    out.overlap_rms = 0;
    std::vector<std::optional<CPose2D>> pose_a(a.size()), pose_b(b.size());
    for (std::size_t i = 0; i < a.size(); ++i) pose_a[i] = a[i].T_map_sensor;
    for (std::size_t j = 0; j < b.size(); ++j)
        if (b[j].T_map_sensor) pose_b[j] = T + *b[j].T_map_sensor;
    out.overlap_counts = {};
    out.overlap_pairs =
        overlapFramePairs(a, b, maps_a, maps_b, pose_a, pose_b, params, icp, &out.overlap_counts);
    if (out.overlap_pairs.size() < static_cast<std::size_t>(params.overlap_min_pairs)) {
        out.overlap_note = "only " + std::to_string(out.overlap_pairs.size()) +
                           " frame pair(s) over the overlap agree";
        return false;
    }
    std::vector<CPose2D> Ts, at_b;
    std::vector<double> scores;
    for (const auto& p : out.overlap_pairs) {
        Ts.push_back(p.T_mapa_mapb);
        at_b.push_back(*b[static_cast<std::size_t>(p.b)].T_map_sensor);
        scores.push_back(p.score);
    }
    const auto fit = fitOverlap(Ts, at_b, inverseScoreWeights(scores), params.overlap_arm);
    out.overlap_inliers = fit.inliers;
    out.overlap_rms = fit.rms;
    if (fit.inliers < static_cast<std::size_t>(params.overlap_min_pairs)) {
        out.overlap_note = "only " + std::to_string(fit.inliers) + " inlier frame pair(s)";
        return false;
    }
    const auto& q = b[static_cast<std::size_t>(out.best_b)].T_map_sensor;
    if (!transformsAgree(fit.T_mapa_mapb,
                         out.T_submap,
                         Eigen::Vector2d(q->x(), q->y()),
                         params.consistency_translation,
                         params.consistency_rotation)) {
        out.overlap_note = "the fit moves the best pair beyond the consistency tolerance";
        return false;
    }
    out.T_mapa_mapb = fit.T_mapa_mapb;
    out.covariance = fit.covariance;
    out.overlap_fitted = true;
    return true;
}

std::pair<std::size_t, std::size_t> window(std::size_t centre, std::size_t size, int radius) {
    const auto r = static_cast<std::size_t>(std::max(0, radius));
    return {centre >= r ? centre - r : 0, std::min(size - 1, centre + r)};
}

}  // namespace

bool transformsAgree(const CPose2D& T1,
                     const CPose2D& T2,
                     const Eigen::Vector2d& at_b,
                     double translation_tolerance,
                     double rotation_tolerance) {
    const auto p1 = T1.composePoint(mrpt::math::TPoint2D(at_b.x(), at_b.y()));
    const auto p2 = T2.composePoint(mrpt::math::TPoint2D(at_b.x(), at_b.y()));
    const double d = std::hypot(p1.x - p2.x, p1.y - p2.y);
    const double dphi = std::abs(std::remainder(T1.phi() - T2.phi(), 2 * M_PI));
    return d <= translation_tolerance && dphi <= rotation_tolerance;
}

std::vector<PairTransform> overlapFramePairs(std::span<const KeyframeDescriptor> a,
                                             std::span<const KeyframeDescriptor> b,
                                             std::span<const std::optional<CPose2D>> pose_a,
                                             std::span<const std::optional<CPose2D>> pose_b,
                                             const MergeParams& params,
                                             const similarity::IcpEvalParams& icp) {
    LineMaps maps_a(a, params), maps_b(b, params);
    return overlapFramePairs(a, b, maps_a, maps_b, pose_a, pose_b, params, icp);
}

PairMerge mergePairFrom(std::span<const KeyframeDescriptor> a,
                        std::span<const KeyframeDescriptor> b,
                        const similarity::MatchResult& match,
                        int best_a,
                        int best_b,
                        const CPose2D& T_initial,
                        const MergeParams& params,
                        const similarity::IcpEvalParams& icp) {
    PairMerge out;
    out.best_a = best_a;
    out.best_b = best_b;
    if (best_a < 0 || best_b < 0 || static_cast<std::size_t>(best_a) >= a.size() ||
        static_cast<std::size_t>(best_b) >= b.size())
        throw std::invalid_argument("mergePairFrom: best pair out of range");
    const auto ia = static_cast<std::size_t>(best_a), jb = static_cast<std::size_t>(best_b);
    if (!a[ia].T_map_sensor || !b[jb].T_map_sensor)
        throw std::invalid_argument("mergePairFrom: the best pair's keyframes have no map pose");
    const CPose2D X_a = *a[ia].T_map_sensor, X_b = *b[jb].T_map_sensor;
    const auto settings = icp.settings();
    const bool has_stages = match.stage.rows() == static_cast<Eigen::Index>(a.size()) &&
                            match.stage.cols() == static_cast<Eigen::Index>(b.size());

    // 1. The submap pair: the high-similarity frame pairs around the best pair, each aligned by
    //    ICP from the transform the best pair implies.
    LineMaps maps_a(a, params), maps_b(b, params);
    const auto [a_lo, a_hi] = window(ia, a.size(), params.neighbourhood);
    const auto [b_lo, b_hi] = window(jb, b.size(), params.neighbourhood);
    for (std::size_t i = a_lo; i <= a_hi; ++i) {
        if (!a[i].T_map_sensor || a[i].points.size() < 3) continue;
        for (std::size_t j = b_lo; j <= b_hi; ++j) {
            if (!b[j].T_map_sensor || b[j].points.size() < 3) continue;
            const bool is_best = i == ia && j == jb;
            if (has_stages && !is_best) {
                const auto st = static_cast<Stage>(
                    match.stage(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
                if (st == Stage::Excluded || st == Stage::DroppedAttribute) continue;
            }
            const CPose2D init = (-*a[i].T_map_sensor) + T_initial + *b[j].T_map_sensor;
            if (std::hypot(init.x(), init.y()) > params.pair_max_distance) continue;
            const auto aligned = alignPair(a, b, i, j, maps_a, maps_b, init, icp, settings);
            if (!aligned) continue;
            const PairTransform& p = *aligned;
            // A pair whose ICP left the neighbourhood of the initial transform found another
            // minimum (a corridor's aliasing, a repeated room): not part of this overlap.
            const auto& q = b[j].T_map_sensor;
            if (!transformsAgree(p.T_mapa_mapb,
                                 T_initial,
                                 Eigen::Vector2d(q->x(), q->y()),
                                 params.consistency_translation,
                                 params.consistency_rotation))
                continue;
            if (is_best) out.best_score = p.score;
            out.pairs.push_back(p);
        }
    }
    std::stable_sort(out.pairs.begin(), out.pairs.end(), [](const auto& x, const auto& y) {
        return x.score < y.score;
    });
    if (out.pairs.empty()) {
        out.reason = "no frame pair of the submap pair passes the ICP check";
        return out;
    }

    // 2. The number of pairs averaged: the one that minimises the submap pair's matching error.
    const registration::LineMap2D sub_a(similarity::submapPoints(a, ia, params.neighbourhood));
    const registration::LineMap2D sub_b(similarity::submapPoints(b, jb, params.neighbourhood));
    const auto subPose = [&](const CPose2D& T_mapa_mapb) { return (-X_a) + T_mapa_mapb + X_b; };
    const std::size_t k_max =
        std::min(out.pairs.size(), static_cast<std::size_t>(std::max(1, params.max_pairs)));
    std::size_t best_k = 1;
    for (std::size_t k = 1; k <= k_max; ++k) {
        const CPose2D T = meanOf(std::span(out.pairs).first(k));
        out.error_by_count.push_back(
            registration::twoWayScore(sub_a, sub_b, subPose(T), icp.score_match_distance).score);
        if (out.error_by_count.back() < out.error_by_count[best_k - 1]) best_k = k;
    }
    out.pairs_used = best_k;
    out.T_mean = meanOf(std::span(out.pairs).first(best_k));

    // 3. The final ICP of the whole submap pair, and the uncertainty of its result.
    const auto r =
        registration::alignPointToLine(sub_a, sub_b.points(), subPose(out.T_mean), settings);
    const auto fs = registration::twoWayScore(sub_a, sub_b, r.pose, icp.score_match_distance);
    out.final_score = fs.score;
    out.final_matched_fraction = fs.matched_fraction;
    // T_mapa_mapb = X_a (+) T_sub (+) X_b^-1, and its covariance carried through both compositions.
    mrpt::poses::CPosePDFGaussian pdf(r.pose, mrpt::math::CMatrixDouble33(r.covariance));
    pdf.changeCoordinatesReference(X_a);
    pdf += -X_b;
    out.T_mapa_mapb = pdf.mean;
    out.covariance = pdf.cov.asEigen();

    for (const auto& p : out.pairs) {
        const auto& q = b[static_cast<std::size_t>(p.b)].T_map_sensor;
        out.consistent_pairs += transformsAgree(p.T_mapa_mapb,
                                                out.T_mapa_mapb,
                                                Eigen::Vector2d(q->x(), q->y()),
                                                params.agreement_translation,
                                                params.agreement_rotation);
    }
    if (!(out.final_score < params.accept_score) ||
        out.final_matched_fraction < icp.min_matched_fraction) {
        out.reason = "the submap pair does not align (final score " +
                     std::to_string(out.final_score) + " m^2, matched " +
                     std::to_string(out.final_matched_fraction) + ")";
        return out;
    }
    out.free_space_conflict = similarity::freeSpaceConflict(a,
                                                            ia,
                                                            b,
                                                            jb,
                                                            params.conflict_radius,
                                                            out.T_mapa_mapb,
                                                            params.conflict_cell,
                                                            params.conflict_margin);
    if (out.free_space_conflict > params.max_conflict) {
        out.refuted = true;
        out.reason = "the merged maps contradict each other: " +
                     std::to_string(100 * out.free_space_conflict) +
                     " % of one robot's points lie in space the other saw free";
        return out;
    }
    if (out.consistent_pairs < static_cast<std::size_t>(params.min_consistent_pairs)) {
        out.reason = "only " + std::to_string(out.consistent_pairs) +
                     " frame pair(s) agree with the transform (need " +
                     std::to_string(params.min_consistent_pairs) + ")";
        return out;
    }
    // Two ACES splits merged 18 m / 178 deg and 1.8 m / 91 deg wrong at their pairs with 3 of
    // 25 and 3 of 83 frame pairs agreeing; right merges on the Radish splits had >= 33 %.
    if (static_cast<double>(out.consistent_pairs) <
        params.min_consistent_share * static_cast<double>(out.pairs.size())) {
        out.refuted = true;
        out.reason = "only " + std::to_string(out.consistent_pairs) + " of the " +
                     std::to_string(out.pairs.size()) +
                     " frame pairs agree with the transform (need a share of " +
                     std::to_string(params.min_consistent_share) + ")";
        return out;
    }
    out.merged = true;
    out.T_submap = out.T_mapa_mapb;
    if (params.overlap_fit)
        for (int round = 0; round < params.overlap_rounds; ++round) {
            const CPose2D T = out.T_mapa_mapb;
            if (!fitWholeOverlap(a, b, maps_a, maps_b, params, icp, out, T)) break;
        }
    // Wherever the transform puts a B keyframe next to an A keyframe (the overlap fit's
    // candidates), the two must have seen the same place. An alias fits only where the
    // building repeats: on the 57 Radish splits (doc/merge.md) ACES's five aliases had 26-77 %
    // of those pairs confirming (12 m slides along a corridor 28 %, half-turns 26-77 %), the
    // right merges 84-100 % (the simulator's 100 %). The counts are those of the transform the
    // fit last started from; a refused candidate lets the next one be tried.
    if (params.overlap_fit && params.overlap_min_agreement > 0) {
        const auto& n = out.overlap_counts;
        // The fit's inliers when it ran, else the pairs that passed (fewer than it needs).
        const std::size_t agreeing =
            out.overlap_inliers > 0 ? out.overlap_inliers : out.overlap_pairs.size();
        const auto disagreeing = static_cast<std::size_t>(n.candidates) - agreeing;
        if (n.candidates > 0 &&
            static_cast<double>(agreeing) <
                params.overlap_min_agreement * static_cast<double>(n.candidates) &&
            disagreeing >= static_cast<std::size_t>(params.overlap_min_pairs)) {
            out.merged = false;
            out.refuted = true;
            out.reason = "only " + std::to_string(agreeing) + " of the " +
                         std::to_string(n.candidates) +
                         " keyframe pairs the transform brings together confirm it (" +
                         std::to_string(n.icp_failed) + " fail the ICP check; need a share of " +
                         std::to_string(params.overlap_min_agreement) + ")";
        }
    }
    return out;
}

PairMerge mergePair(std::span<const KeyframeDescriptor> a,
                    std::span<const KeyframeDescriptor> b,
                    const similarity::MatchResult& match,
                    const MergeParams& params,
                    const similarity::IcpEvalParams& icp) {
    // The accepted candidates, best first: when the best pair's merge fails a check (repeated
    // structure can make a wrong pair score best), the next distinct transform is tried.
    // After a merge, the ambiguity test (MergeParams::ambiguity_ratio): candidates of a
    // comparable score with another transform are tried as well.
    std::optional<PairMerge> first, merged;
    std::vector<CPose2D> failed;
    std::vector<MergeAttempt> attempts;
    int tried = 0;
    for (const auto& c : match.candidates) {
        if (!c.accepted) continue;
        if (merged && !(c.icp_score < params.ambiguity_ratio * merged->best_score)) break;
        const auto ia = static_cast<std::size_t>(c.a), jb = static_cast<std::size_t>(c.b);
        if (ia >= a.size() || jb >= b.size() || !a[ia].T_map_sensor || !b[jb].T_map_sensor)
            throw std::invalid_argument("mergePair: a candidate's keyframes have no map pose");
        const CPose2D T0 = *a[ia].T_map_sensor + c.T_a_b + (-*b[jb].T_map_sensor);
        const Eigen::Vector2d at(b[jb].T_map_sensor->x(), b[jb].T_map_sensor->y());
        const auto agrees = [&](const CPose2D& f) {
            return transformsAgree(
                f, T0, at, params.consistency_translation, params.consistency_rotation);
        };
        if (std::any_of(failed.begin(), failed.end(), agrees)) continue;
        if (merged && agrees(merged->T_mapa_mapb)) continue;
        ++tried;
        auto out = mergePairFrom(a, b, match, c.a, c.b, T0, params, icp);
        out.best_score = c.icp_score;
        out.candidates_tried = tried;
        attempts.push_back({c.a, c.b, c.icp_score, out.merged, out.refuted, out.reason});
        out.attempts = attempts;
        if (out.merged && merged) {
            merged->merged = false;
            merged->ambiguous = true;
            merged->candidates_tried = tried;
            merged->attempts = attempts;
            merged->reason = "ambiguous: keyframe pairs " + std::to_string(merged->best_a) + "/" +
                             std::to_string(merged->best_b) + " and " + std::to_string(out.best_a) +
                             "/" + std::to_string(out.best_b) +
                             " both merge, with transforms that disagree and comparable scores";
            return *merged;
        }
        if (out.merged) {
            if (params.ambiguity_ratio <= 0) return out;
            merged = std::move(out);
            continue;
        }
        // A transform the evidence contradicts is not tried again; one that lacked support
        // around this keyframe pair may pass from another pair's neighbourhood.
        if (out.refuted || !params.retry_unsupported) failed.push_back(T0);
        if (!first) first = std::move(out);
    }
    if (merged) {
        merged->candidates_tried = tried;
        merged->attempts = attempts;
        return *merged;
    }
    if (!first) {
        PairMerge out;
        out.reason = "no accepted keyframe pair (no overlap found)";
        return out;
    }
    first->candidates_tried = tried;
    first->attempts = attempts;
    first->reason += " (best candidate; " + std::to_string(tried) +
                     " distinct candidate transform(s) tried, none passed)";
    return *first;
}

}  // namespace coopmap::merge
