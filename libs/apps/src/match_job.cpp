// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/match_job.h"

#include <coopmap/apps/merge_job.h>
#include <coopmap/core/atomic_file.h>
#include <coopmap/core/stopwatch.h>
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/io/rawlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "coopmap/apps/keyframe_source.h"
#include "json_pose.h"

namespace coopmap::apps {
namespace fs = std::filesystem;

KeyframeAnalysis analyzeKeyframe(const core::Keyframe& kf, const AllParams& params) {
    KeyframeAnalysis a;
    const auto* scan = std::get_if<core::ScanFrame>(&kf.data);
    if (scan) {
        const auto pts = scan->points();
        a.extraction = features::extractClusters2D(pts, params.extraction);
    } else {
        a.extraction = features::extractClusters(std::get<core::LidarFrame>(kf.data).points,
                                                 params.extraction);
    }
    a.features = features::fitFeatures(a.extraction.clusters, params.fitting);
    a.features.ground_status = a.extraction.ground_status;
    a.features.ground = a.extraction.ground;
    a.features.counts = a.extraction.counts;
    a.descriptor = similarity::describeKeyframe(
        kf.index, a.features, a.extraction.clusters, params.fitting.canonical_size);
    // The keyframe's sensor pose in its local map, projected to the plane (submap check).
    a.descriptor.T_map_sensor = mrpt::poses::CPose2D(kf.T_map_sensor);
    // The verification's wider view: the same structure points over context_window.
    if (params.icp.context_radius > 0 &&
        params.icp.context_window > params.extraction.window_half_size) {
        auto wide = params.extraction;
        wide.window_half_size = params.icp.context_window;
        const auto ext =
            scan ? features::extractClusters2D(scan->points(), wide)
                 : features::extractClusters(std::get<core::LidarFrame>(kf.data).points, wide);
        for (const auto& c : ext.clusters)
            a.descriptor.context_points.insert(
                a.descriptor.context_points.end(), c.points.begin(), c.points.end());
    }
    return a;
}

std::vector<similarity::KeyframeDescriptor> loadKeyframeDescriptors(
    const fs::path& dir, const AllParams& params, std::vector<Eigen::Vector3d>* up_in_map) {
    if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": not a local-map folder");
    std::vector<similarity::KeyframeDescriptor> out;
    forEachKeyframe(dir, params.mapping.keyframe_every, [&](core::Keyframe&& kf) {
        auto a = analyzeKeyframe(kf, params);
        // The floor's normal seen from this keyframe, in the local map's frame.
        if (up_in_map && std::holds_alternative<core::LidarFrame>(kf.data) &&
            a.extraction.ground_status == features::GroundStatus::Fitted)
            up_in_map->push_back(kf.T_map_sensor.getRotationMatrix().asEigen() *
                                 a.extraction.ground.normal);
        out.push_back(std::move(a.descriptor));
    });
    // Beyond the paper: features fitted on each keyframe's neighbourhood (DescriptorParams).
    if (params.descriptor.neighbours > 0)
        out = similarity::describeNeighbourhoods(
            out, params.descriptor, params.extraction, params.fitting);
    return out;
}

namespace {
std::string matrixCsv(const Eigen::MatrixXf& m) {
    std::ostringstream os;
    os.precision(6);
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        for (Eigen::Index c = 0; c < m.cols(); ++c) {
            if (c) os << ',';
            if (!std::isnan(m(r, c))) os << m(r, c);
        }
        os << '\n';
    }
    return os.str();
}

nlohmann::ordered_json candidateJson(const similarity::Candidate& c,
                                     std::span<const similarity::KeyframeDescriptor> a,
                                     std::span<const similarity::KeyframeDescriptor> b) {
    nlohmann::ordered_json j;
    j["a"] = a[static_cast<std::size_t>(c.a)].keyframe;
    j["b"] = b[static_cast<std::size_t>(c.b)].keyframe;
    j["p_av"] = c.p_av;
    j["p_dv"] = c.distribution.p_dv;
    j["p_dv_terms"] = {{"5x5", c.distribution.s5x5},
                       {"4x5", c.distribution.s4x5},
                       {"5x4", c.distribution.s5x4},
                       {"4x4", c.distribution.s4x4}};
    j["quarter_turns"] = c.distribution.quarter_turns;
    j["score"] = std::isfinite(c.icp_score) ? nlohmann::ordered_json(c.icp_score) : nullptr;
    j["matched_fraction"] = c.matched_fraction;
    j["submap_score"] =
        std::isfinite(c.submap_score) ? nlohmann::ordered_json(c.submap_score) : nullptr;
    j["context_conflict"] =
        std::isfinite(c.context_conflict) ? nlohmann::ordered_json(c.context_conflict) : nullptr;
    j["min_constraint"] = c.min_constraint;
    j["ambiguous"] = c.ambiguous;
    j["accepted"] = c.accepted;
    j["T_a_b"] = pose2dJson(c.T_a_b);
    return j;
}
}  // namespace

similarity::Widening matchWidening(const AllParams& params) {
    return {params.merge.fallback_keep_best, 1.0, {}};
}

MatchReport runMatch(const fs::path& localmap_a,
                     const fs::path& localmap_b,
                     const fs::path& out_dir,
                     const AllParams& params) {
    MatchReport rep;
    const auto t0 = std::chrono::steady_clock::now();
    const auto a = loadKeyframeDescriptors(localmap_a, params);
    const auto b = loadKeyframeDescriptors(localmap_b, params);
    rep.features_time = core::secondsSince(t0);
    rep.keyframes_a = a.size();
    rep.keyframes_b = b.size();
    // The funnel as the merge runs it, and the best pair is the overlap the merge accepts: the
    // candidate it merged from, with the merged transform, moved to the overlap. The ICP
    // stage's own best-scoring candidate is an alias as often as not where structure repeats
    // (the ACES corridors, doc/similarity.md); the merge's checks tell them apart.
    auto mm = matchAndMerge(a, b, params, /*full_distribution=*/true);
    rep.result = std::move(mm.match);
    rep.widened_to = rep.result.widened_to;
    rep.result.best.reset();
    if (mm.merge.merged) {
        const auto ia = static_cast<std::size_t>(mm.merge.best_a);
        const auto jb = static_cast<std::size_t>(mm.merge.best_b);
        similarity::Candidate best;
        const auto it = std::find_if(
            rep.result.candidates.begin(), rep.result.candidates.end(), [&](const auto& c) {
                return c.a == mm.merge.best_a && c.b == mm.merge.best_b;
            });
        if (it != rep.result.candidates.end()) {
            best = *it;
        } else {
            best.a = mm.merge.best_a;
            best.b = mm.merge.best_b;
        }
        best.T_a_b = (-*a[ia].T_map_sensor) + mm.merge.T_mapa_mapb + *b[jb].T_map_sensor;
        if (params.icp.recentre_best) similarity::recentreBest(best, a, b, params.icp);
        rep.result.best = best;
    }
    writeMatchOutputs(out_dir,
                      localmap_a,
                      localmap_b,
                      a,
                      b,
                      rep.result,
                      rep.features_time,
                      rep.widened_to,
                      mm.merge.merged ? std::string() : mm.merge.reason);
    return rep;
}

void writeMatchOutputs(const fs::path& out_dir,
                       const fs::path& localmap_a,
                       const fs::path& localmap_b,
                       std::span<const similarity::KeyframeDescriptor> a,
                       std::span<const similarity::KeyframeDescriptor> b,
                       const similarity::MatchResult& r,
                       double features_time,
                       int widened_to,
                       const std::optional<std::string>& merge_reason) {
    nlohmann::ordered_json j;
    j["a"] = fs::absolute(localmap_a).string();
    j["b"] = fs::absolute(localmap_b).string();
    j["keyframes"] = {{"a", a.size()}, {"b", b.size()}};
    j["stages_csv"] =
        "stages.csv: per pair the stage reached: 0 excluded (too few features), "
        "1 dropped by P_av, 2 by direction, 3 by P_dv, 4 rejected by ICP, 5 accepted";
    j["funnel"] = {{"pairs", r.funnel.pairs},
                   {"attribute", r.funnel.attribute},
                   {"direction", r.funnel.direction},
                   {"distribution", r.funnel.distribution},
                   {"icp", r.funnel.icp}};
    // 0: the paper's ICP stage (topology keep_best pairs); else the stage was widened to this
    // many pairs because none of the first ones passed (the funnel and timings are the widened
    // run's, the timings include the first run's)
    j["widened_to"] = widened_to;
    j["timing_s"] = {{"features", features_time},
                     {"attribute", r.timing.attribute},
                     {"topology", r.timing.topology},
                     {"icp", r.timing.icp},
                     {"icp_keyframes", r.timing.icp_keyframes},
                     {"icp_submaps", r.timing.icp_submaps},
                     {"icp_verification", r.timing.icp_verification}};
    if (merge_reason)
        j["best_verified_by"] = merge_reason->empty() ? "merge" : "no merge: " + *merge_reason;
    if (r.best) {
        const auto c = candidateJson(*r.best, a, b);
        j["best"] = {{"a", c["a"]}, {"b", c["b"]}, {"score", c["score"]}, {"T_a_b", c["T_a_b"]}};
    } else {
        j["best"] = nullptr;
        j["no_overlap_reason"] =
            merge_reason ? "no merge: " + *merge_reason
            : r.candidates.empty()
                ? "no pair survived the attribute and topology stages"
                : "no surviving pair aligned with an ICP score under accept_score and "
                  "without free-space conflict";
    }
    auto& cands = j["candidates"] = nlohmann::ordered_json::array();
    for (const auto& c : r.candidates) cands.push_back(candidateJson(c, a, b));

    fs::create_directories(out_dir);
    core::writeTextFileAtomically(out_dir / "P_av.csv", matrixCsv(r.P_av));
    core::writeTextFileAtomically(out_dir / "P_dv.csv", matrixCsv(r.P_dv));
    core::writeTextFileAtomically(out_dir / "stages.csv", matrixCsv(r.stage.cast<float>()));
    std::optional<std::pair<int, int>> mark;
    if (r.best) mark = std::pair{r.best->a, r.best->b};
    saveHeatmap(out_dir / "P_av.png", r.P_av, -1.f, 1.f, "attribute similarity P_av", mark);
    saveHeatmap(out_dir / "P_dv.png", r.P_dv, 0.f, 1.f, "distribution similarity P_dv", mark);
    core::writeTextFileAtomically(out_dir / "match.json", j.dump(2) + "\n");
}

}  // namespace coopmap::apps
