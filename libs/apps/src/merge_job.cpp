// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/merge_job.h"

#include <coopmap/apps/match_job.h>
#include <coopmap/core/atomic_file.h>
#include <coopmap/core/stopwatch.h>
#include <coopmap/features/extraction.h>
#include <coopmap/io/ply.h>
#include <coopmap/io/tum.h>
#include <coopmap/merge/joint_refine.h>
#include <mrpt/maps/CSimplePointsMap.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "json_pose.h"
#include "png.h"
#include "report_html.h"

namespace coopmap::apps {
namespace fs = std::filesystem;
using mrpt::poses::CPose2D;
using mrpt::poses::CPose3D;

namespace {
using Clock = std::chrono::steady_clock;
using core::secondsSince;

/// Colours of robots 0, 1, ... (RGB), distinct on white and on each other.
constexpr std::array<std::array<std::uint8_t, 3>, 8> kPalette{{{230, 25, 75},
                                                               {0, 130, 200},
                                                               {60, 180, 75},
                                                               {245, 130, 48},
                                                               {145, 30, 180},
                                                               {70, 170, 170},
                                                               {240, 50, 230},
                                                               {128, 128, 0}}};
std::array<std::uint8_t, 3> robotColour(std::size_t k) { return kPalette[k % kPalette.size()]; }

CPose3D lift(const CPose2D& T, double z) { return CPose3D(T.x(), T.y(), z, T.phi(), 0, 0); }

nlohmann::ordered_json matrixJson(const Eigen::Matrix3d& m) {
    auto j = nlohmann::ordered_json::array();
    for (int r = 0; r < 3; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2)});
    return j;
}

/// Height of B's map origin in A's map: both robots' sensors are at the same height over the
/// shared floor where they overlap, so it is the mean of z_a(i) - z_b(j) over the pairs used.
double zOffset(const LocalMapData& a, const LocalMapData& b, const merge::PairMerge& m) {
    if (a.keyframe_poses.size() != a.keyframes.size() ||
        b.keyframe_poses.size() != b.keyframes.size() || m.pairs_used == 0)
        return 0.0;
    double sum = 0;
    for (std::size_t k = 0; k < m.pairs_used; ++k) {
        const auto& p = m.pairs[k];
        sum += (a.T_level_map + a.keyframe_poses[static_cast<std::size_t>(p.a)].pose).z() -
               (b.T_level_map + b.keyframe_poses[static_cast<std::size_t>(p.b)].pose).z();
    }
    return sum / static_cast<double>(m.pairs_used);
}

std::string pairName(int a, int b) {
    return "match_" + std::to_string(a) + "_" + std::to_string(b);
}

/// The top view of the merged map: points coloured by robot, trajectories, starts and ends.
void saveTopView(const fs::path& png,
                 const std::vector<io::ColoredPoint>& cloud,
                 const std::vector<std::optional<core::Trajectory>>& trajectories,
                 double resolution) {
    Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& p : cloud) {
        lo = lo.cwiseMin(p.p.head<2>().cast<double>());
        hi = hi.cwiseMax(p.p.head<2>().cast<double>());
    }
    for (const auto& t : trajectories)
        if (t)
            for (const auto& s : *t) {
                lo = lo.cwiseMin(Eigen::Vector2d(s.pose.x(), s.pose.y()));
                hi = hi.cwiseMax(Eigen::Vector2d(s.pose.x(), s.pose.y()));
            }
    if (!(hi.x() >= lo.x())) lo = hi = Eigen::Vector2d::Zero();
    lo -= Eigen::Vector2d(1, 1);
    hi += Eigen::Vector2d(1, 1);
    // At most 3000 pixels a side.
    const double res = std::max(resolution, std::max(hi.x() - lo.x(), hi.y() - lo.y()) / 3000.0);
    const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / res));
    const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / res)) + 40;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto px = [&](double x, double y) {
        return cv::Point(static_cast<int>((x - lo.x()) / res),
                         static_cast<int>((hi.y() - y) / res) + 40);
    };
    for (const auto& p : cloud) {
        const auto q = px(p.p.x(), p.p.y());
        if (q.x >= 0 && q.y >= 40 && q.x < w && q.y < h)
            img.at<cv::Vec3b>(q) = cv::Vec3b(p.rgb[2], p.rgb[1], p.rgb[0]);
    }
    for (std::size_t k = 0; k < trajectories.size(); ++k) {
        if (!trajectories[k] || trajectories[k]->empty()) continue;
        const auto c = robotColour(k);
        const cv::Scalar col(c[2] * 0.6, c[1] * 0.6, c[0] * 0.6);
        std::vector<cv::Point> line;
        for (const auto& s : *trajectories[k]) line.push_back(px(s.pose.x(), s.pose.y()));
        cv::polylines(img, line, false, col, 2, cv::LINE_AA);
        cv::circle(img, line.front(), 6, col, cv::FILLED, cv::LINE_AA);
        cv::rectangle(
            img, line.back() - cv::Point(6, 6), line.back() + cv::Point(6, 6), col, cv::FILLED);
        const cv::Point legend(10 + static_cast<int>(k) * 110, 25);
        cv::rectangle(img,
                      legend - cv::Point(0, 12),
                      legend + cv::Point(14, 2),
                      cv::Scalar(c[2], c[1], c[0]),
                      cv::FILLED);
        cv::putText(img,
                    "robot " + std::to_string(k),
                    legend + cv::Point(20, 0),
                    cv::FONT_HERSHEY_SIMPLEX,
                    0.5,
                    cv::Scalar(0, 0, 0),
                    1,
                    cv::LINE_AA);
    }
    // Scale bar: 5 m.
    const int bar = static_cast<int>(5.0 / res);
    cv::line(img, cv::Point(w - bar - 20, 25), cv::Point(w - 20, 25), cv::Scalar(0, 0, 0), 2);
    cv::putText(img,
                "5 m",
                cv::Point(w - bar / 2 - 35, 18),
                cv::FONT_HERSHEY_SIMPLEX,
                0.45,
                cv::Scalar(0, 0, 0),
                1,
                cv::LINE_AA);
    savePng(png, img);
}

/// The joint refinement (merge::refineJointly) of the merged robots: their descriptor keyframes
/// and, per accepted pair, the frame pairs over its overlap (the overlap fit's, else the submap
/// pair's) as links. Per robot, the planar correction of each keyframe (T_after = C + T_before in
/// the global frame) and the keyframes' times; empty for robots left rigid.
struct Refined {
    merge::JointRefinement result;
    std::vector<std::vector<double>> times;
    std::vector<std::vector<CPose2D>> corrections;
    std::vector<std::vector<CPose2D>> before;  ///< the rigid merge's global keyframe poses
};

Refined refineMerged(const std::vector<LocalMapData>& robots,
                     const MergeReport& rep,
                     const AllParams& all) {
    const auto& params = all.refine;
    const std::size_t n = robots.size();
    Refined out;
    out.before.resize(n);
    out.times.resize(n);
    out.corrections.resize(n);
    std::vector<std::vector<CPose2D>> M(n);
    std::vector<std::optional<CPose2D>> T = rep.frames.T_global_robot;
    for (std::size_t r = 0; r < n; ++r) {
        const auto& R = robots[r];
        for (const auto& d : R.keyframes) {
            if (!d.T_map_sensor ||
                static_cast<std::size_t>(d.keyframe) >= R.keyframe_poses.size()) {
                M[r].clear();
                out.times[r].clear();
                T[r].reset();  // no poses for every keyframe: left rigid
                break;
            }
            M[r].push_back(*d.T_map_sensor);
            out.times[r].push_back(R.keyframe_poses[static_cast<std::size_t>(d.keyframe)].t);
        }
    }
    // The links of every accepted pair of robots in the global frame: `pairsOf(po)` gives its
    // frame pairs, each becomes the relative pose of its two keyframes.
    const auto collect = [&](const auto& pairsOf) {
        std::vector<merge::KeyframeLink> links;
        for (std::size_t k = 0; k < rep.pairs.size(); ++k) {
            const auto& po = rep.pairs[k];
            const auto ra = static_cast<std::size_t>(po.a), rb = static_cast<std::size_t>(po.b);
            if (!rep.edges[k].accepted || !T[ra] || !T[rb]) continue;
            for (const auto& pt : pairsOf(po))
                links.push_back({po.a,
                                 pt.a,
                                 po.b,
                                 pt.b,
                                 (-M[ra][static_cast<std::size_t>(pt.a)]) + pt.T_mapa_mapb +
                                     M[rb][static_cast<std::size_t>(pt.b)],
                                 pt.covariance});
        }
        return links;
    };
    if (!T[static_cast<std::size_t>(rep.frames.root)]) {
        out.result.note = "the root robot's keyframes have no poses";
        return out;
    }
    // First round: the overlap fit's frame pairs (the submap pair's when the fit was not used).
    out.result = merge::refineJointly(
        M,
        T,
        collect([](const PairOutcome& po) {
            const auto& m = po.merge;
            return m.overlap_fitted
                       ? m.overlap_pairs
                       : std::vector<merge::PairTransform>(
                             m.pairs.begin(),
                             m.pairs.begin() + static_cast<std::ptrdiff_t>(m.pairs_used));
        }),
        rep.frames.root,
        params);
    // Further rounds: the links collected again around the refined poses (the parts of the
    // overlap the rigid merge left too far apart come within reach), solved again.
    merge::MergeParams around = all.merge;
    if (params.link_distance > 0) around.overlap_distance = params.link_distance;
    if (params.link_tolerance > 0) around.overlap_tolerance = params.link_tolerance;
    if (params.link_submap_radius >= 0) around.pair_submap_radius = params.link_submap_radius;
    for (int round = 1; round < params.rounds && out.result.applied; ++round) {
        const auto& G = out.result.T_global_keyframe;
        const auto refinedPairs = [&](const PairOutcome& po) {
            const auto& Ga = G[static_cast<std::size_t>(po.a)];
            const auto& Gb = G[static_cast<std::size_t>(po.b)];
            const std::vector<std::optional<CPose2D>> pa(Ga.begin(), Ga.end()),
                pb(Gb.begin(), Gb.end());
            return merge::overlapFramePairs(robots[static_cast<std::size_t>(po.a)].keyframes,
                                            robots[static_cast<std::size_t>(po.b)].keyframes,
                                            pa,
                                            pb,
                                            around,
                                            all.icp);
        };
        auto next = merge::refineJointly(M, T, collect(refinedPairs), rep.frames.root, params);
        if (!next.applied) break;
        next.iterations += out.result.iterations;
        out.result = std::move(next);
    }
    for (std::size_t r = 0; r < n; ++r) {
        if (!T[r]) continue;
        std::vector<CPose2D> b;
        for (std::size_t k = 0; k < M[r].size(); ++k) {
            b.push_back(*T[r] + M[r][k]);
            out.corrections[r].push_back(out.result.T_global_keyframe[r][k] + (-b.back()));
        }
        out.before[r] = std::move(b);
        if (!out.result.applied) {
            out.corrections[r].clear();
            out.times[r].clear();
        }
    }
    return out;
}

}  // namespace

LocalMapData loadLocalMap(const fs::path& dir, const AllParams& params) {
    LocalMapData d;
    d.dir = fs::absolute(dir);
    const auto t0 = Clock::now();
    std::vector<Eigen::Vector3d> ups;
    d.keyframes = loadKeyframeDescriptors(dir, params, &ups);
    d.features_time = secondsSince(t0);
    // The map's up direction: the mean floor normal, recomputed without the normals more than
    // 2 deg off (ramps, a table top taken for the floor).
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    for (const auto& u : ups) up += u.normalized();
    if (up.norm() > 0) {
        up.normalize();
        Eigen::Vector3d robust = Eigen::Vector3d::Zero();
        for (const auto& u : ups)
            if (u.normalized().dot(up) > std::cos(2 * M_PI / 180)) {
                robust += u.normalized();
                ++d.floor_normals;
            }
        if (d.floor_normals > 0) {
            const Eigen::Matrix3d R = features::levelingRotation(robust.normalized());
            d.T_level_map = CPose3D(mrpt::math::CMatrixDouble33(R), mrpt::math::TPoint3D(0, 0, 0));
        }
    }
    d.trajectory = io::loadTum(dir / "trajectory.tum");
    d.keyframe_poses = io::loadTum(dir / "keyframes.tum");
    if (d.keyframes.empty()) throw std::runtime_error(dir.string() + ": no keyframes");
    return d;
}

std::vector<std::pair<int, int>> parseRobotPairs(const std::string& list, int n) {
    std::vector<std::pair<int, int>> out;
    std::istringstream is(list);
    std::string item;
    while (std::getline(is, item, ',')) {
        const auto dash = item.find('-');
        std::size_t ea = 0, eb = 0;
        int a = -1, b = -1;
        try {
            if (dash == std::string::npos) throw std::invalid_argument("no dash");
            a = std::stoi(item.substr(0, dash), &ea);
            b = std::stoi(item.substr(dash + 1), &eb);
        } catch (const std::exception&) {
            throw std::invalid_argument("--pairs: '" + item + "' is not of the form A-B");
        }
        if (ea != dash || eb != item.size() - dash - 1)
            throw std::invalid_argument("--pairs: '" + item + "' is not of the form A-B");
        if (a < 0 || b < 0 || a >= n || b >= n || a == b)
            throw std::invalid_argument("--pairs: '" + item + "': robots are 0 .. " +
                                        std::to_string(n - 1) + " and must differ");
        out.emplace_back(a, b);
    }
    if (out.empty()) throw std::invalid_argument("--pairs: empty list");
    return out;
}

MatchedMerge matchAndMerge(std::span<const similarity::KeyframeDescriptor> a,
                           std::span<const similarity::KeyframeDescriptor> b,
                           const AllParams& params,
                           bool full_distribution) {
    const similarity::MatchParams mp{params.attribute, params.topology, params.icp};
    MatchedMerge out;
    const auto t = Clock::now();
    std::optional<merge::PairMerge> first, widened;
    double merge_s = 0;
    auto wide = matchWidening(params);
    wide.enough = [&](const similarity::MatchResult& r) {
        const auto tm = Clock::now();
        auto m = merge::mergePair(a, b, r, params.merge, params.icp);
        merge_s += secondsSince(tm);
        const bool merged = m.merged;
        (first ? widened : first) = std::move(m);
        return merged;
    };
    out.match = similarity::matchKeyframes(a, b, mp, full_distribution, &wide);
    if (!first) {  // not judged: fewer than keep_best direction survivors, no widening
        const auto tm = Clock::now();
        first = merge::mergePair(a, b, out.match, params.merge, params.icp);
        merge_s += secondsSince(tm);
    }
    out.match_time = secondsSince(t) - merge_s;
    out.merge_time = merge_s;
    if (out.match.widened_to > 0 && widened && widened->merged) {
        out.merge = std::move(*widened);
        out.merge.widened = true;
    } else {
        out.merge = std::move(*first);
        if (widened)
            out.merge.reason += "; also with the ICP stage widened to " +
                                std::to_string(params.merge.fallback_keep_best) + " pairs";
    }
    return out;
}

MergeReport runMerge(const std::vector<fs::path>& localmaps,
                     const fs::path& out_dir,
                     const AllParams& params,
                     const MergeOptions& options,
                     const std::vector<std::pair<std::string, double>>& extra_timing) {
    const auto t0 = Clock::now();
    std::vector<LocalMapData> robots;
    for (const auto& d : localmaps) robots.push_back(loadLocalMap(d, params));
    auto extra = extra_timing;
    extra.emplace_back("load_and_features", secondsSince(t0));
    auto opt = options;
    if (!opt.wall_start) opt.wall_start = t0;
    return runMerge(robots, out_dir, params, opt, extra);
}

MergeReport runMerge(const std::vector<LocalMapData>& robots,
                     const fs::path& out_dir,
                     const AllParams& params,
                     const MergeOptions& options,
                     const std::vector<std::pair<std::string, double>>& extra_timing) {
    const auto t_start = Clock::now();
    const int n = static_cast<int>(robots.size());
    if (n < 1) throw std::invalid_argument("merge: no local maps");
    if ((options.keyframe_pair || options.initial_T_mapa_mapb) && n != 2)
        throw std::invalid_argument("merge: a given keyframe pair needs exactly two robots");
    MergeReport rep;
    std::vector<std::pair<int, int>> pairs = options.pairs;
    if (pairs.empty())
        for (int a = 0; a < n; ++a)
            for (int b = a + 1; b < n; ++b) pairs.emplace_back(a, b);
    fs::create_directories(out_dir);

    // Every robot pair: the funnel, then the submap merge.
    const similarity::MatchParams mp{params.attribute, params.topology, params.icp};
    for (const auto& [ia, ib] : pairs) {
        const auto& A = robots[static_cast<std::size_t>(ia)];
        const auto& B = robots[static_cast<std::size_t>(ib)];
        PairOutcome po;
        po.a = ia;
        po.b = ib;
        auto t = Clock::now();
        if (options.keyframe_pair) {
            po.match = similarity::matchKeyframes(
                A.keyframes, B.keyframes, mp, /*full_distribution=*/options.write_match_folders);
            po.match_time = secondsSince(t);
            t = Clock::now();
            const auto [ka, kb] = *options.keyframe_pair;
            if (ka < 0 || kb < 0 || static_cast<std::size_t>(ka) >= A.keyframes.size() ||
                static_cast<std::size_t>(kb) >= B.keyframes.size())
                throw std::invalid_argument("merge: keyframe pair out of range");
            CPose2D T0;
            if (options.initial_T_mapa_mapb) {
                T0 = *options.initial_T_mapa_mapb;
            } else {
                // Start from the candidate's ICP if the funnel tried this pair, else from the
                // pair's canonical-frame hypothesis.
                CPose2D T_a_b = similarity::hypothesis(A.keyframes[static_cast<std::size_t>(ka)],
                                                       B.keyframes[static_cast<std::size_t>(kb)],
                                                       0,
                                                       0,
                                                       0);
                for (const auto& c : po.match.candidates)
                    if (c.a == ka && c.b == kb) T_a_b = c.T_a_b;
                T0 = *A.keyframes[static_cast<std::size_t>(ka)].T_map_sensor + T_a_b +
                     (-*B.keyframes[static_cast<std::size_t>(kb)].T_map_sensor);
            }
            po.merge = merge::mergePairFrom(
                A.keyframes, B.keyframes, po.match, ka, kb, T0, params.merge, params.icp);
            po.merge_time = secondsSince(t);
        } else {
            auto mm = matchAndMerge(A.keyframes, B.keyframes, params, options.write_match_folders);
            po.match = std::move(mm.match);
            po.merge = std::move(mm.merge);
            po.match_time = mm.match_time;
            po.merge_time = mm.merge_time;
        }
        // match_<a>_<b>/ shows the match the merge used (widened_to says when it was widened).
        if (options.write_match_folders)
            writeMatchOutputs(out_dir / pairName(ia, ib),
                              A.dir,
                              B.dir,
                              A.keyframes,
                              B.keyframes,
                              po.match,
                              A.features_time + B.features_time,
                              po.match.widened_to);
        po.z_offset = zOffset(A, B, po.merge);
        rep.match_time += po.match_time;
        rep.merge_time += po.merge_time;

        merge::RobotEdge e;
        e.a = ia;
        e.b = ib;
        e.accepted = po.merge.merged;
        e.reason = po.merge.reason;
        e.T_mapa_mapb = po.merge.T_mapa_mapb;
        e.covariance = po.merge.covariance;
        e.z_offset = po.z_offset;
        e.score = po.merge.final_score;
        if (po.merge.best_b >= 0) {
            const auto& q = B.keyframes[static_cast<std::size_t>(po.merge.best_b)].T_map_sensor;
            if (q) e.at_b = Eigen::Vector2d(q->x(), q->y());
        }
        rep.edges.push_back(e);
        rep.pairs.push_back(std::move(po));
    }
    auto t = Clock::now();
    rep.frames = merge::joinRobots(n, rep.edges, params.merge);
    rep.merge_time += secondsSince(t);

    // The joint refinement (beyond the paper).
    t = Clock::now();
    Refined refined;
    if (params.refine.enabled)
        refined = refineMerged(robots, rep, params);
    else
        refined.result.note = "switched off ([merge.refine] enabled = false)";
    rep.refine_time = secondsSince(t);
    rep.merge_time += rep.refine_time;

    // Outputs.
    t = Clock::now();
    std::vector<std::optional<CPose3D>> T_global(static_cast<std::size_t>(n));
    std::vector<std::optional<core::Trajectory>> global_tr(static_cast<std::size_t>(n));
    std::vector<io::ColoredPoint> cloud, walls;  // walls: the top view's height band
    for (int k = 0; k < n; ++k) {
        const auto& T2 = rep.frames.T_global_robot[static_cast<std::size_t>(k)];
        if (!T2) continue;
        const auto& R = robots[static_cast<std::size_t>(k)];
        const CPose3D T =
            lift(*T2, rep.frames.z_global_robot[static_cast<std::size_t>(k)]) + R.T_level_map;
        T_global[static_cast<std::size_t>(k)] = T;
        auto tr = R.trajectory.transformed(T);
        // The joint refinement bends the trajectory: each frame by the correction interpolated
        // between its keyframes', each map point by its nearest keyframe's.
        static const std::vector<CPose2D> none_c;
        static const std::vector<double> none_t;
        const bool bent = static_cast<std::size_t>(k) < refined.corrections.size();
        const auto& C = bent ? refined.corrections[static_cast<std::size_t>(k)] : none_c;
        const auto& times = bent ? refined.times[static_cast<std::size_t>(k)] : none_t;
        if (!C.empty()) {
            core::Trajectory bent;
            for (const auto& s : tr)
                bent.push_back(s.t, lift(merge::correctionAt(times, C, s.t), 0) + s.pose);
            tr = std::move(bent);
        }
        global_tr[static_cast<std::size_t>(k)] = std::move(tr);
        io::saveTum(out_dir / ("robot_" + std::to_string(k) + ".global.tum"),
                    *global_tr[static_cast<std::size_t>(k)]);
        mrpt::maps::CSimplePointsMap kf_xy;
        if (!C.empty())
            for (const auto& P : refined.before[static_cast<std::size_t>(k)])
                kf_xy.insertPoint(static_cast<float>(P.x()), static_cast<float>(P.y()), 0);
        if (fs::exists(R.dir / "map.ply")) {
            const auto colour = robotColour(static_cast<std::size_t>(k));
            for (auto p : io::loadPly(R.dir / "map.ply")) {
                auto q = T.composePoint(mrpt::math::TPoint3D(p.p.x(), p.p.y(), p.p.z()));
                if (!C.empty()) {
                    float d2 = 0;
                    const auto near = kf_xy.kdTreeClosestPoint2D(
                        static_cast<float>(q.x), static_cast<float>(q.y), d2);
                    q = lift(C[near], 0).composePoint(q);
                }
                p.p = Eigen::Vector3f(
                    static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z));
                p.rgb = colour;
                cloud.push_back(p);
                // The top view shows what stands 0.25 m .. 2 m over the floor (the sensor is
                // ~0.85 m up), not the floor rings; a 2D map (z = 0) passes whole.
                if (q.z - T.z() > -0.6 && q.z - T.z() < 1.2) walls.push_back(p);
            }
        }
    }
    cloud = io::voxelDownsample(cloud, params.merge.map_voxel);
    io::savePly(out_dir / "global_map.ply", cloud);
    saveTopView(out_dir / "global_map.png",
                io::voxelDownsample(walls, params.merge.map_voxel),
                global_tr,
                params.merge.image_resolution);

    nlohmann::ordered_json j;
    j["global_frame"] = "the local-map frame of robot " + std::to_string(rep.frames.root);
    j["mode"] = options.pairs.empty() ? "all pairs (case 2)" : "given pairs (case 1)";
    // (Arrays are filled before insertion: ordered_json's references move when keys are added.)
    auto jr = nlohmann::ordered_json::array();
    for (int k = 0; k < n; ++k) {
        const auto& T = T_global[static_cast<std::size_t>(k)];
        jr.push_back({{"index", k},
                      {"localmap", robots[static_cast<std::size_t>(k)].dir.string()},
                      {"connected", T.has_value()},
                      {"floor_normals", robots[static_cast<std::size_t>(k)].floor_normals},
                      {"component", rep.frames.component[static_cast<std::size_t>(k)]},
                      {"T_global_robot", T ? pose3dJson(*T) : nlohmann::ordered_json(nullptr)}});
    }
    j["robots"] = jr;
    auto ja = nlohmann::ordered_json::array(), jx = nlohmann::ordered_json::array();
    std::vector<std::string> unconnected;
    for (std::size_t k = 0; k < rep.pairs.size(); ++k) {
        const auto& po = rep.pairs[k];
        const auto& e = rep.edges[k];
        const auto& A = robots[static_cast<std::size_t>(po.a)];
        const auto& B = robots[static_cast<std::size_t>(po.b)];
        nlohmann::ordered_json je;
        je["robots"] = {po.a, po.b};
        je["match"] = pairName(po.a, po.b);
        if (po.merge.best_a >= 0)
            je["best"] = {{"a", A.keyframes[static_cast<std::size_t>(po.merge.best_a)].keyframe},
                          {"b", B.keyframes[static_cast<std::size_t>(po.merge.best_b)].keyframe},
                          {"score", po.merge.best_score}};
        else
            je["best"] = nullptr;
        auto used = nlohmann::ordered_json::array();
        for (std::size_t p = 0; p < po.merge.pairs_used; ++p) {
            const auto& pt = po.merge.pairs[p];
            used.push_back({{"a", A.keyframes[static_cast<std::size_t>(pt.a)].keyframe},
                            {"b", B.keyframes[static_cast<std::size_t>(pt.b)].keyframe},
                            {"score", pt.score},
                            {"T_mapa_mapb", pose2dJson(pt.T_mapa_mapb)}});
        }
        je["pairs_used"] = used;
        je["pairs_checked"] = po.merge.pairs.size();
        je["consistent_pairs"] = po.merge.consistent_pairs;
        je["free_space_conflict"] = po.merge.free_space_conflict;
        je["candidates_tried"] = po.merge.candidates_tried;
        auto attempts = nlohmann::ordered_json::array();
        for (const auto& at : po.merge.attempts)
            attempts.push_back({{"a", A.keyframes[static_cast<std::size_t>(at.a)].keyframe},
                                {"b", B.keyframes[static_cast<std::size_t>(at.b)].keyframe},
                                {"score", at.score},
                                {"merged", at.merged},
                                {"refuted", at.refuted},
                                {"reason", at.reason}});
        je["attempts"] = attempts;
        je["widened_icp_stage"] = po.merge.widened;
        je["error_by_count"] = po.merge.error_by_count;
        je["score"] = po.merge.final_score;
        je["matched_fraction"] = po.merge.final_matched_fraction;
        // B's map frame in A's (both as the local maps store them, i.e. not levelled).
        je["T_a_b"] =
            pose3dJson((-A.T_level_map) + lift(po.merge.T_mapa_mapb, po.z_offset) + B.T_level_map);
        je["overlap_fit"] = {
            {"applied", po.merge.overlap_fitted},
            {"frame_pairs", po.merge.overlap_pairs.size()},
            {"candidates", po.merge.overlap_counts.candidates},
            {"icp_failed", po.merge.overlap_counts.icp_failed},
            {"moved", po.merge.overlap_counts.moved},
            {"inliers", po.merge.overlap_inliers},
            {"rms_m", po.merge.overlap_rms},
            {"note", po.merge.overlap_note},
            {"T_a_b_submap",
             pose3dJson((-A.T_level_map) + lift(po.merge.T_submap, po.z_offset) + B.T_level_map)}};
        je["covariance"] = matrixJson(po.merge.covariance);
        je["covariance_order"] = "x [m], y [m], yaw [rad] of T_a_b in robot a's map frame";
        je["time_s"] = {{"match", po.match_time}, {"merge", po.merge_time}};
        if (e.accepted) {
            ja.push_back(je);
        } else {
            je["reason"] = e.reason;
            jx.push_back(je);
        }
    }
    for (int k = 0; k < n; ++k)
        if (!T_global[static_cast<std::size_t>(k)])
            unconnected.push_back("robot " + std::to_string(k) + " (" +
                                  robots[static_cast<std::size_t>(k)].dir.filename().string() +
                                  "): no accepted overlap with the global component");
    j["edges"] = ja;
    j["rejected"] = jx;
    j["unconnected"] = unconnected;
    j["pose_graph_iterations"] = rep.frames.graph_iterations;
    {
        const auto& r = refined.result;
        j["refinement"] = {
            {"enabled", params.refine.enabled},
            {"applied", r.applied},
            {"note", r.note},
            {"links_used", r.links_used},
            {"links_dropped", r.links_dropped},
            {"own_loops", r.own_loops},
            {"iterations", r.iterations},
            {"link_rms_before_m", r.link_rms_before},
            {"link_rms_after_m", r.link_rms_after},
            {"max_step_change_m", r.max_step_change},
            {"max_turn_change_deg", r.max_turn_change * 180 / M_PI},
            {"time_s", rep.refine_time},
            {"meaning",
             "robot_<k>.global.tum and global_map.ply are the refined trajectories and map; "
             "T_global_robot is the rigid merge's transform"}};
    }
    rep.write_time = secondsSince(t);

    nlohmann::ordered_json jt;
    for (const auto& [k, v] : extra_timing) jt[k] = v;
    jt["match"] = rep.match_time;
    jt["merge"] = rep.merge_time;
    jt["write"] = rep.write_time;
    jt["wall_to_global_map"] = secondsSince(options.wall_start.value_or(t_start));
    j["timing_s"] = jt;
    core::writeTextFileAtomically(out_dir / "timing.json", jt.dump(2) + "\n");
    core::writeTextFileAtomically(out_dir / "merge.json", j.dump(2) + "\n");
    writeReportHtml(out_dir, j);
    return rep;
}

}  // namespace coopmap::apps
