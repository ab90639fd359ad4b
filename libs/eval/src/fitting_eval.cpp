// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/fitting_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <span>

namespace coopmap::eval {
const char* toString(MissReason r) {
    switch (r) {
        case MissReason::None:
            return "none";
        case MissReason::NotExtracted:
            return "not_extracted";
        case MissReason::Merged:
            return "merged";
        case MissReason::Noise:
            return "noise";
        case MissReason::OtherType:
            return "other_type";
        case MissReason::NotScored:
            return "not_scored";
    }
    return "?";
}

double distanceToPrimitive(const sim::Primitive& pr, const Eigen::Vector2d& p) {
    using Kind = sim::Primitive::Kind;
    switch (pr.kind) {
        case Kind::Segment: {
            const Eigen::Vector2d d = pr.b - pr.a;
            const double L2 = d.squaredNorm();
            const double t = L2 > 0 ? std::clamp((p - pr.a).dot(d) / L2, 0.0, 1.0) : 0.0;
            return (pr.a + t * d - p).norm();
        }
        case Kind::Arc: {
            const Eigen::Vector2d q = p - pr.a;
            double ang = std::atan2(q.y(), q.x()) - pr.angle_from;
            ang = std::fmod(ang, 2 * M_PI);
            if (ang < 0) ang += 2 * M_PI;
            if (ang <= pr.angle_span) return std::abs(q.norm() - pr.radius);
            const auto end = [&](double a) {
                return (pr.a + pr.radius * Eigen::Vector2d(std::cos(a), std::sin(a)) - p).norm();
            };
            return std::min(end(pr.angle_from), end(pr.angle_from + pr.angle_span));
        }
        case Kind::Cylinder:
            return std::abs((p - pr.a).norm() - pr.radius);
        case Kind::Box: {
            const Eigen::Vector2d d = p - pr.a;
            const Eigen::Vector2d q(pr.cos_yaw * d.x() + pr.sin_yaw * d.y(),
                                    -pr.sin_yaw * d.x() + pr.cos_yaw * d.y());
            const Eigen::Vector2d e = q.cwiseAbs() - pr.b;
            if (e.x() > 0 || e.y() > 0) return e.cwiseMax(0.0).norm();
            return -std::max(e.x(), e.y());
        }
    }
    return std::numeric_limits<double>::infinity();
}

namespace {
constexpr int kMergedMinPoints = 5;  // the extraction's smallest cluster

bool partInRun(int part, int first, int last) {
    if (first <= last) return part >= first && part <= last;
    return part >= first || part <= last;  // a closed wall's run wraps
}
}  // namespace

KeyframeFitScore scoreKeyframe(const features::KeyframeFeatures& kf,
                               const std::vector<std::vector<Eigen::Vector2d>>& clusters,
                               const sim::SceneGeometry& g,
                               std::span<const TruthItem> items,
                               const FittingEvalParams& p) {
    const double band_lo = g.floorZ() + 0.1, band_hi = g.floorZ() + 2.5;  // eq. 5
    // Primitives near the clusters and within the height band.
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const auto& c : clusters)
        for (const auto& q : c) {
            lo = lo.cwiseMin(q);
            hi = hi.cwiseMax(q);
        }
    std::vector<int> prims;
    if (lo.x() <= hi.x()) {
        const Eigen::Vector2d mid = (lo + hi) / 2;
        const double reach = (hi - lo).norm() / 2 + p.point_tolerance;
        for (std::size_t i = 0; i < g.primitives().size(); ++i) {
            const auto& pr = g.primitives()[i];
            if (pr.z_max < band_lo || pr.z_min > band_hi) continue;
            if (distanceToPrimitive(pr, mid) <= reach) prims.push_back(static_cast<int>(i));
        }
    }
    // Primitive -> truth item.
    const auto itemOf = [&](int prim) {
        const auto& pr = g.primitives()[static_cast<std::size_t>(prim)];
        for (std::size_t k = 0; k < items.size(); ++k) {
            const auto& it = items[k];
            for (const auto& o : it.joined)  // runs of other walls joined to this one
                if (o.structure == pr.structure && pr.part >= 0 && o.piece == pr.piece &&
                    partInRun(pr.part, o.first_part, o.last_part))
                    return static_cast<int>(k);
            if (it.structure != pr.structure) continue;
            if (pr.kind != sim::Primitive::Kind::Segment) return static_cast<int>(k);
            if (pr.part >= 0 && it.piece == pr.piece &&
                partInRun(pr.part, it.first_part, it.last_part))
                return static_cast<int>(k);
        }
        return -1;
    };
    std::map<int, int> item_of_prim;
    std::vector<int> item_points(items.size(), 0);  // most points of one cluster on each item
    // Item of each point of each cluster (-1: none).
    std::vector<std::vector<int>> point_item(clusters.size());
    for (std::size_t c = 0; c < clusters.size(); ++c) {
        point_item[c].assign(clusters[c].size(), -1);
        for (std::size_t i = 0; i < clusters[c].size(); ++i) {
            const auto& q = clusters[c][i];
            int best = -1;
            double bd = p.point_tolerance;
            for (const int pi : prims) {
                const double d =
                    distanceToPrimitive(g.primitives()[static_cast<std::size_t>(pi)], q);
                if (d <= bd) {
                    bd = d;
                    best = pi;
                }
            }
            if (best < 0) continue;
            auto it = item_of_prim.find(best);
            if (it == item_of_prim.end()) it = item_of_prim.emplace(best, itemOf(best)).first;
            point_item[c][i] = it->second;
        }
    }
    // The item with most votes, if it holds min_point_share of the `total` points voted on.
    const auto majority = [&](const std::map<int, int>& votes,
                              double total) -> std::pair<int, int> {
        int item = -1, n = 0;
        for (const auto& [k, v] : votes)
            if (v > n) {
                item = k;
                n = v;
            }
        if (item >= 0 && static_cast<double>(n) < p.min_point_share * total) return {-1, 0};
        return {item, n};
    };
    // The item holding most of a set of points (cluster or feature), if min_point_share.
    const auto voteItem = [&](std::size_t c, std::span<const int> idx) -> std::pair<int, int> {
        std::map<int, int> votes;
        const auto vote = [&](std::size_t i) {
            if (point_item[c][i] >= 0) ++votes[point_item[c][i]];
        };
        if (idx.empty())
            for (std::size_t i = 0; i < point_item[c].size(); ++i) vote(i);
        else
            for (const int i : idx)
                if (i >= 0 && static_cast<std::size_t>(i) < point_item[c].size())
                    vote(static_cast<std::size_t>(i));
        const double total = static_cast<double>(idx.empty() ? point_item[c].size() : idx.size());
        if (idx.empty())
            for (const auto& [k, v] : votes) {
                auto& m = item_points[static_cast<std::size_t>(k)];
                m = std::max(m, v);
            }
        return majority(votes, total);
    };

    KeyframeFitScore s;
    s.cluster_item.assign(clusters.size(), -1);
    for (std::size_t c = 0; c < clusters.size(); ++c) s.cluster_item[c] = voteItem(c, {}).first;
    const auto nf = kf.features.size();
    // A feature belongs to the item holding most of its own points (a segmented cluster gives
    // several features, each on its own structure).
    std::vector<int> feature_votes(nf, 0);
    s.feature_item.assign(nf, -1);
    s.feature_correct.assign(nf, false);
    s.item_feature.assign(items.size(), -1);
    s.item_miss.assign(items.size(), MissReason::NotExtracted);
    std::vector<bool> scored(items.size(), true);
    for (std::size_t k = 0; k < items.size(); ++k)
        if (items[k].type == sim::StructureType::RectColumn && items[k].faces < p.rect_min_faces) {
            scored[k] = false;
            s.item_miss[k] = MissReason::NotScored;
        }
    // A feature bridged across clusters (Feature::joined) votes with all its points.
    const auto voteJoined = [&](const features::Feature& ft) -> std::pair<int, int> {
        std::map<int, int> votes;
        double total = 0;
        const auto part = [&](int c, const std::vector<int>& idx) {
            if (c < 0 || static_cast<std::size_t>(c) >= clusters.size()) return;
            const auto& pi = point_item[static_cast<std::size_t>(c)];
            for (const int i : idx) {
                if (i < 0 || static_cast<std::size_t>(i) >= pi.size()) continue;
                total += 1;
                if (pi[static_cast<std::size_t>(i)] >= 0) ++votes[pi[static_cast<std::size_t>(i)]];
            }
        };
        part(ft.cluster, ft.points);
        for (const auto& j : ft.joined) part(j.cluster, j.points);
        return majority(votes, total);
    };
    for (std::size_t f = 0; f < nf; ++f) {
        const int c = kf.features[f].cluster;
        if (c < 0 || static_cast<std::size_t>(c) >= clusters.size()) continue;
        const auto [item, n] = kf.features[f].joined.empty()
                                   ? voteItem(static_cast<std::size_t>(c), kf.features[f].points)
                                   : voteJoined(kf.features[f]);
        s.feature_item[f] = item;
        feature_votes[f] = n;
    }
    // The right-typed feature with most points on each item is its correct fit.
    for (std::size_t f = 0; f < nf; ++f) {
        const int k = s.feature_item[f];
        if (k < 0 || !scored[static_cast<std::size_t>(k)]) continue;
        if (static_cast<int>(kf.features[f].type) !=
            static_cast<int>(items[static_cast<std::size_t>(k)].type))
            continue;
        int& best = s.item_feature[static_cast<std::size_t>(k)];
        if (best < 0 || feature_votes[f] > feature_votes[static_cast<std::size_t>(best)])
            best = static_cast<int>(f);
    }
    for (std::size_t k = 0; k < items.size(); ++k)
        if (s.item_feature[k] >= 0)
            s.feature_correct[static_cast<std::size_t>(s.item_feature[k])] = true;
    // Why the others were missed: a feature on them has another type; a cluster mostly on them
    // fitted no type there; their points are in clusters mostly on something else; too few.
    for (std::size_t k = 0; k < items.size(); ++k) {
        if (!scored[k]) continue;
        if (s.item_feature[k] >= 0) {
            s.item_miss[k] = MissReason::None;
            continue;
        }
        if (item_points[k] >= kMergedMinPoints) s.item_miss[k] = MissReason::Merged;
        for (std::size_t c = 0; c < clusters.size(); ++c)
            if (s.cluster_item[c] == static_cast<int>(k)) s.item_miss[k] = MissReason::Noise;
        for (std::size_t f = 0; f < nf; ++f)
            if (s.feature_item[f] == static_cast<int>(k)) s.item_miss[k] = MissReason::OtherType;
    }
    for (std::size_t k = 0; k < items.size(); ++k) {
        if (!scored[k] || !sim::isFeatureType(items[k].type)) continue;
        const auto t = static_cast<std::size_t>(items[k].type);
        ++s.truth[t];
        if (s.item_feature[k] >= 0) ++s.correct[t];
    }
    for (std::size_t f = 0; f < nf; ++f) {
        if (s.feature_correct[f]) continue;
        const int k = s.feature_item[f];
        if (k >= 0 && !scored[static_cast<std::size_t>(k)]) continue;  // on an unscored column
        ++s.wrong[static_cast<std::size_t>(kf.features[f].type)];
    }
    return s;
}

}  // namespace coopmap::eval
