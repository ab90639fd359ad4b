// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/features_job.h"

#include <coopmap/core/atomic_file.h>
#include <coopmap/eval/fitting_eval.h>
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/io/tum.h>
#include <coopmap/sim/geometry.h>
#include <coopmap/sim/scene.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coopmap/apps/keyframe_source.h"
#include "drawing_impl.h"

namespace coopmap::apps {
namespace fs = std::filesystem;
using features::FeatureType;
using nlohmann::ordered_json;

double FittingTally::accuracy(int t) const {
    const auto i = static_cast<std::size_t>(t);
    return truth[i] > 0 ? static_cast<double>(correct[i]) / truth[i] : std::nan("");
}

double FittingTally::fittingAccuracy(int t) const {
    const auto i = static_cast<std::size_t>(t);
    const int n = truth[i] - not_extracted[i];
    return n > 0 ? static_cast<double>(correct[i]) / n : std::nan("");
}

double FittingTally::overallAccuracy() const {
    int n = 0, c = 0;
    for (std::size_t i = 0; i < 6; ++i) {
        n += truth[i];
        c += correct[i];
    }
    return n > 0 ? static_cast<double>(c) / n : std::nan("");
}

namespace {
constexpr double kDeg = 180.0 / M_PI;
const char* const kTypeNames[6] = {"l_w", "a_w", "p_f", "p_F", "a_c", "r_c"};

ordered_json vec(const Eigen::Vector2d& p) { return ordered_json::array({p.x(), p.y()}); }

ordered_json geometryJson(const features::FeatureGeometry& g, FeatureType t) {
    ordered_json j;
    auto& v = j["vertices"] = ordered_json::array();
    for (const auto& p : g.vertices) v.push_back(vec(p));
    if (t == FeatureType::a_w || t == FeatureType::a_c) {
        j["centre"] = vec(g.centre);
        j["radius"] = g.radius;
        j["span_deg"] = g.span * kDeg;
    } else {
        auto& f = j["feet"] = ordered_json::array();
        for (const auto& p : g.feet) f.push_back(vec(p));
    }
    return j;
}

ordered_json keyframeJson(const core::Keyframe& k, const features::KeyframeFeatures& f) {
    ordered_json j;
    j["index"] = k.index;
    j["frame"] = k.frame_index;
    j["timestamp"] = k.timestamp;
    j["ground_status"] = features::toString(f.ground_status);
    j["ground"] = {{"normal", {f.ground.normal.x(), f.ground.normal.y(), f.ground.normal.z()}},
                   {"d", f.ground.d},
                   {"inliers", f.ground.inliers},
                   {"rms", f.ground.rms}};
    j["counts"] = {{"input", f.counts.input},
                   {"height_kept", f.counts.height_kept},
                   {"voxels_3d", f.counts.voxels_3d},
                   {"voxels_2d", f.counts.voxels_2d},
                   {"voxels_overhead", f.counts.voxels_overhead},
                   {"voxels_low", f.counts.voxels_low},
                   {"clusters_found", f.counts.clusters_found},
                   {"clusters_small", f.counts.clusters_small},
                   {"clusters_low", f.counts.clusters_low}};
    j["G"] = f.G;
    j["noise_clusters"] = f.noise_clusters;
    if (f.main_feature >= 0)
        j["main_line"] = {{"feature", f.main_feature}, {"segment", f.main_segment}};
    else
        j["main_line"] = nullptr;
    j["T_canon_sensor"] = {{"x", f.T_canon_sensor.x()},
                           {"y", f.T_canon_sensor.y()},
                           {"yaw_deg", f.T_canon_sensor.phi() * kDeg}};
    auto& fs_ = j["features"] = ordered_json::array();
    for (const auto& ft : f.features) {
        ordered_json e;
        e["type"] = features::toString(ft.type);
        e["cluster"] = ft.cluster;
        if (!ft.joined.empty()) {
            auto& jc = e["joined_clusters"] = ordered_json::array();
            for (const auto& part : ft.joined) jc.push_back(part.cluster);
        }
        e["num_points"] = ft.num_points;
        e["fit_error"] = ft.fit_error;
        e["max_height"] = std::isfinite(ft.max_height) ? ordered_json(ft.max_height) : nullptr;
        e["length"] = ft.length();
        e["sensor"] = geometryJson(ft.sensor, ft.type);
        e["canonical"] = geometryJson(ft.canonical, ft.type);
        fs_.push_back(e);
    }
    auto& rel = j["relations"] = ordered_json::array();
    for (const auto& r : f.relations)
        rel.push_back({{"a", r.a},
                       {"seg_a", r.seg_a},
                       {"b", r.b},
                       {"seg_b", r.seg_b},
                       {"kind", features::toString(r.kind)},
                       {"angle_deg", r.angle * kDeg}});
    auto& kinds = j["relation_kinds"] = ordered_json::array();
    for (int d = 0; d < 3; ++d)
        if (f.relation_kinds & (1u << d))
            kinds.push_back(features::toString(features::Direction(d)));
    return j;
}

// ---- PNG ------------------------------------------------------------------------------------
void saveKeyframePng(const fs::path& png,
                     const core::Keyframe& k,
                     const features::KeyframeFeatures& f,
                     const std::vector<features::Cluster>& clusters,
                     double window_half,
                     double canonical_size) {
    const cv::Mat img = drawKeyframeFeaturesBgr(k, f, clusters, window_half, canonical_size);
    core::writeFileAtomically(png, [&](const fs::path& tmp) {
        if (!cv::imwrite(tmp.string() + ".png", img))
            throw std::runtime_error(png.string() + ": cannot write PNG");
        fs::rename(tmp.string() + ".png", tmp);
    });
}

// ---- truth ----------------------------------------------------------------------------------
struct TruthKeyframe {
    int index = 0, frame = 0;
    double t = 0;
    std::vector<eval::TruthItem> items;
};

struct Truth {
    fs::path dir;
    std::string scene_name;
    int robot = 0;
    std::unique_ptr<sim::SceneGeometry> geometry;
    core::Trajectory gt;
    std::vector<TruthKeyframe> keyframes;  ///< by time

    [[nodiscard]] const TruthKeyframe* at(double t) const {
        auto it = std::lower_bound(
            keyframes.begin(), keyframes.end(), t - 5e-3, [](const TruthKeyframe& k, double v) {
                return k.t < v;
            });
        if (it != keyframes.end() && std::abs(it->t - t) < 5e-3) return &*it;
        return nullptr;
    }
};

Truth loadTruth(const fs::path& dir,
                const fs::path& input,
                const AllParams& params,
                const FeaturesOptions& o) {
    Truth tr;
    tr.dir = dir;
    const fs::path file = dir / "truth.json";
    if (!fs::exists(file))
        throw std::runtime_error(file.string() +
                                 ": missing (--truth wants a `coopmap simulate` output folder)");
    nlohmann::json j;
    try {
        std::ifstream in(file);
        j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        throw std::runtime_error(file.string() + ": " + e.what());
    }
    try {
        tr.scene_name = j.at("scene").get<std::string>();
        const sim::Scene scene = o.scene ? sim::loadScene(*o.scene) : sim::findScene(tr.scene_name);
        tr.geometry = std::make_unique<sim::SceneGeometry>(
            scene, params.sim_truth.corner_angle_min, params.sim_truth.corner_angle_max);
        const auto& structs = j.at("structures");
        std::map<std::string, int> index_of;
        for (std::size_t i = 0; i < tr.geometry->structures().size(); ++i)
            index_of[tr.geometry->structures()[i].id] = static_cast<int>(i);
        if (structs.size() != tr.geometry->structures().size())
            throw std::runtime_error("its structures do not match scene '" + tr.scene_name +
                                     "' (edited since the simulation? pass --scene FILE.json)");
        const auto& robots = j.at("robots");
        const nlohmann::json* robot = nullptr;
        const std::string name = recordingName(input);
        for (const auto& r : robots) {
            const int idx = r.at("index").get<int>();
            if (o.robot > 0 ? idx == o.robot : (r.at("rawlog").get<std::string>() == name))
                robot = &r;
        }
        if (!robot && o.robot == 0 && robots.size() == 1) robot = &robots[0];
        if (!robot)
            throw std::runtime_error(o.robot > 0
                                         ? "no robot " + std::to_string(o.robot)
                                         : "no robot recorded '" + name + "' (pass --robot K)");
        tr.robot = robot->at("index").get<int>();
        tr.gt = io::loadTum(dir / robot->at("gt_tum").get<std::string>());
        for (const auto& k : robot->at("keyframes")) {
            TruthKeyframe tk;
            tk.index = k.at("index").get<int>();
            tk.frame = k.at("frame").get<int>();
            tk.t = k.at("t").get<double>();
            for (const auto& v : k.at("visible")) {
                eval::TruthItem it;
                it.id = v.at("id").get<std::string>();
                const auto f = index_of.find(it.id);
                if (f == index_of.end())
                    throw std::runtime_error("unknown structure '" + it.id + "'");
                it.structure = f->second;
                const std::string type = v.at("type").get<std::string>();
                int t = -1;
                for (int q = 0; q < 6; ++q)
                    if (type == kTypeNames[q]) t = q;
                if (t < 0) continue;
                it.type = static_cast<sim::StructureType>(t);
                if (v.contains("piece")) {
                    it.piece = v["piece"].get<int>();
                    it.first_part = v.at("segments").at(0).get<int>();
                    it.last_part = v.at("segments").at(1).get<int>();
                }
                if (v.contains("faces")) it.faces = v["faces"].get<int>();
                if (v.contains("joined"))
                    for (const auto& w : v["joined"]) {
                        const auto fw = index_of.find(w.at("id").get<std::string>());
                        if (fw == index_of.end())
                            throw std::runtime_error("unknown structure '" +
                                                     w.at("id").get<std::string>() + "'");
                        it.joined.push_back({fw->second,
                                             w.at("piece").get<int>(),
                                             w.at("segments").at(0).get<int>(),
                                             w.at("segments").at(1).get<int>()});
                    }
                tk.items.push_back(std::move(it));
            }
            tr.keyframes.push_back(std::move(tk));
        }
        std::sort(tr.keyframes.begin(),
                  tr.keyframes.end(),
                  [](const TruthKeyframe& a, const TruthKeyframe& b) { return a.t < b.t; });
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(file.string() + ": " + e.what());
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(file.string() + ": " + e.what());
    }
    return tr;
}

/// Time offset of a return at a bearing, from the frame's own points (0 without per-point time).
class BearingClock {
public:
    explicit BearingClock(const core::Keyframe& k) {
        const auto* lf = std::get_if<core::LidarFrame>(&k.data);
        if (!lf) return;
        std::vector<double> sum(kBins, 0.0);
        std::vector<int> n(kBins, 0);
        for (const auto& p : lf->points) {
            if (p.time <= 0) continue;
            const auto b = bin(std::atan2(p.y, p.x));
            sum[b] += p.time;
            ++n[b];
        }
        t_.assign(kBins, -1.0);
        bool any = false;
        for (std::size_t b = 0; b < kBins; ++b)
            if (n[b] > 0) {
                t_[b] = sum[b] / n[b];
                any = true;
            }
        if (!any) t_.clear();
    }
    [[nodiscard]] double at(double bearing) const {
        if (t_.empty()) return 0;
        const auto b0 = bin(bearing);
        for (std::size_t d = 0; d < kBins / 2; ++d) {  // the nearest bin with returns
            if (t_[(b0 + d) % kBins] >= 0) return t_[(b0 + d) % kBins];
            if (t_[(b0 + kBins - d) % kBins] >= 0) return t_[(b0 + kBins - d) % kBins];
        }
        return 0;
    }

private:
    static constexpr std::size_t kBins = 720;
    static std::size_t bin(double a) {
        const double u = (a + M_PI) / (2 * M_PI);
        return std::min(kBins - 1, static_cast<std::size_t>(std::max(0.0, u * kBins)));
    }
    std::vector<double> t_;
};

/// The clusters' points in the world's XY plane: each point through the true sensor pose at the
/// time it was measured (bearing -> time offset), so that a turn's motion distortion does not
/// move it off its structure.
std::vector<std::vector<Eigen::Vector2d>> clustersInWorld(
    const std::vector<features::Cluster>& clusters,
    const core::Keyframe& k,
    const core::Trajectory& gt) {
    const BearingClock clock(k);
    std::map<long, mrpt::poses::CPose3D> pose_of;  // by time offset in 0.1 ms
    const auto poseAt = [&](double dt) -> const mrpt::poses::CPose3D& {
        const long key = std::lround(dt * 1e4);
        auto it = pose_of.find(key);
        if (it != pose_of.end()) return it->second;
        auto p = gt.interpolate(k.timestamp + static_cast<double>(key) * 1e-4, 0.5);
        if (!p) p = gt.interpolate(k.timestamp, 0.5);
        if (!p)
            throw std::runtime_error("no ground-truth pose at t = " + std::to_string(k.timestamp));
        return pose_of.emplace(key, *p).first->second;
    };
    std::vector<std::vector<Eigen::Vector2d>> out(clusters.size());
    for (std::size_t c = 0; c < clusters.size(); ++c)
        for (const auto& q : clusters[c].points) {
            const auto& T = poseAt(clock.at(std::atan2(q.y(), q.x())));
            const double cy = std::cos(T.yaw()), sy = std::sin(T.yaw());
            out[c].emplace_back(T.x() + cy * q.x() - sy * q.y(), T.y() + sy * q.x() + cy * q.y());
        }
    return out;
}

ordered_json perTypeJson(const std::array<int, 6>& a) {
    ordered_json j;
    for (std::size_t t = 0; t < 6; ++t) j[kTypeNames[t]] = a[t];
    return j;
}
}  // namespace

FeaturesReport runFeatures(const fs::path& input,
                           const fs::path& out_dir,
                           const AllParams& params,
                           const FeaturesOptions& o,
                           const core::ProgressFn& progress) {
    const int every = o.keyframe_every > 0 ? o.keyframe_every : params.mapping.keyframe_every;
    std::optional<Truth> truth;
    if (o.truth) truth = loadTruth(*o.truth, input, params, o);
    FeaturesReport rep;
    FittingTally tally;
    ordered_json kfs = ordered_json::array(), eval_kfs = ordered_json::array();
    double fit_seconds = 0;
    if (o.png) fs::create_directories(out_dir);
    const auto info = forEachKeyframe(input, every, [&](core::Keyframe&& k) {
        const auto t0 = std::chrono::steady_clock::now();
        features::ExtractionResult ex;
        if (const auto* scan = std::get_if<core::ScanFrame>(&k.data)) {
            const auto pts = scan->points();
            ex = features::extractClusters2D(pts, params.extraction);
        } else {
            ex = features::extractClusters(std::get<core::LidarFrame>(k.data).points,
                                           params.extraction);
        }
        auto f = features::fitFeatures(ex.clusters, params.fitting);
        f.ground_status = ex.ground_status;
        f.ground = ex.ground;
        f.counts = ex.counts;
        fit_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        for (std::size_t t = 0; t < 6; ++t) rep.G[t] += f.G[t];
        rep.noise_clusters += f.noise_clusters;
        kfs.push_back(keyframeJson(k, f));
        if (o.png) {
            char name[32];
            std::snprintf(name, sizeof name, "keyframe_%04d.png", k.index);
            saveKeyframePng(out_dir / name,
                            k,
                            f,
                            ex.clusters,
                            params.extraction.window_half_size,
                            params.fitting.canonical_size);
        }
        if (truth) {
            if (const TruthKeyframe* tk = truth->at(k.timestamp)) {
                const auto world = clustersInWorld(ex.clusters, k, truth->gt);
                const auto s = eval::scoreKeyframe(
                    f, world, *truth->geometry, tk->items, params.eval_features);
                ++tally.keyframes_scored;
                for (std::size_t t = 0; t < 6; ++t) {
                    tally.truth[t] += s.truth[t];
                    tally.correct[t] += s.correct[t];
                    tally.wrong[t] += s.wrong[t];
                }
                ordered_json e;
                e["index"] = k.index;
                e["frame"] = k.frame_index;
                e["truth_index"] = tk->index;
                auto& items = e["truth"] = ordered_json::array();
                for (std::size_t i = 0; i < tk->items.size(); ++i) {
                    const auto& it = tk->items[i];
                    const auto t = static_cast<std::size_t>(it.type);
                    switch (s.item_miss[i]) {
                        case eval::MissReason::NotExtracted:
                            ++tally.not_extracted[t];
                            break;
                        case eval::MissReason::Merged:
                            ++tally.merged[t];
                            break;
                        case eval::MissReason::Noise:
                            ++tally.noise[t];
                            break;
                        case eval::MissReason::OtherType:
                            ++tally.other_type[t];
                            break;
                        case eval::MissReason::NotScored:
                            ++tally.not_scored;
                            break;
                        case eval::MissReason::None:
                            break;
                    }
                    ordered_json ij = {{"id", it.id}, {"type", kTypeNames[t]}};
                    if (it.piece >= 0) ij["segments"] = {it.first_part, it.last_part};
                    if (!it.joined.empty()) {
                        auto& jj = ij["joined"] = ordered_json::array();
                        for (const auto& w : it.joined)
                            jj.push_back(
                                truth->geometry->structures()[static_cast<std::size_t>(w.structure)]
                                    .id);
                    }
                    ij["feature"] =
                        s.item_feature[i] >= 0 ? ordered_json(s.item_feature[i]) : nullptr;
                    ij["miss"] = eval::toString(s.item_miss[i]);
                    items.push_back(ij);
                }
                auto& fj = e["features"] = ordered_json::array();
                for (std::size_t q = 0; q < f.features.size(); ++q) {
                    const int it = s.feature_item[q];
                    fj.push_back(
                        {{"type", features::toString(f.features[q].type)},
                         {"on",
                          it >= 0 ? ordered_json(tk->items[static_cast<std::size_t>(it)].id)
                                  : nullptr},
                         {"correct", static_cast<bool>(s.feature_correct[q])}});
                }
                eval_kfs.push_back(e);
            }
        }
        core::report(progress, static_cast<std::size_t>(k.index) + 1, 0, "keyframes");
    });
    rep.input_kind = info.kind;
    rep.keyframes = info.keyframes;
    rep.seconds_per_keyframe =
        info.keyframes ? fit_seconds / static_cast<double>(info.keyframes) : 0;

    ordered_json j;
    j["input"] = fs::absolute(input).string();
    j["input_kind"] = info.kind;
    if (!info.sensor_label.empty()) j["sensor"] = info.sensor_label;
    j["keyframe_every"] = info.keyframe_every;
    if (info.kind == "rawlog") j["frames"] = info.frames;
    j["feature_types"] = kTypeNames;
    j["totals"] = {
        {"keyframes", info.keyframes}, {"G", rep.G}, {"noise_clusters", rep.noise_clusters}};
    j["keyframes"] = std::move(kfs);
    fs::create_directories(out_dir);
    core::writeTextFileAtomically(out_dir / "features.json", j.dump(1) + "\n");

    if (truth) {
        ordered_json e;
        e["truth_dir"] = fs::absolute(truth->dir).string();
        e["scene"] = truth->scene_name;
        e["robot"] = truth->robot;
        e["keyframes"] = info.keyframes;
        e["keyframes_scored"] = tally.keyframes_scored;
        e["params"] = {{"point_tolerance", params.eval_features.point_tolerance},
                       {"min_point_share", params.eval_features.min_point_share},
                       {"rect_min_faces", params.eval_features.rect_min_faces}};
        ordered_json acc;
        for (int t = 0; t < 6; ++t) {
            const double a = tally.accuracy(t);
            acc[kTypeNames[t]] = std::isnan(a) ? ordered_json(nullptr) : ordered_json(a);
        }
        e["per_type_accuracy"] = acc;
        ordered_json fit_acc;
        for (int t = 0; t < 6; ++t) {
            const double a = tally.fittingAccuracy(t);
            fit_acc[kTypeNames[t]] = std::isnan(a) ? ordered_json(nullptr) : ordered_json(a);
        }
        e["per_type_fitting_accuracy"] = fit_acc;
        const double oa = tally.overallAccuracy();
        e["overall_accuracy"] = std::isnan(oa) ? ordered_json(nullptr) : ordered_json(oa);
        e["truth"] = perTypeJson(tally.truth);
        e["correct"] = perTypeJson(tally.correct);
        e["wrong"] = perTypeJson(tally.wrong);
        e["missed"] = {{"not_extracted", perTypeJson(tally.not_extracted)},
                       {"merged", perTypeJson(tally.merged)},
                       {"noise", perTypeJson(tally.noise)},
                       {"other_type", perTypeJson(tally.other_type)}};
        e["not_scored"] = tally.not_scored;
        e["per_keyframe"] = std::move(eval_kfs);
        core::writeTextFileAtomically(out_dir / "fitting_eval.json", e.dump(1) + "\n");
        rep.eval = tally;
    }
    return rep;
}

}  // namespace coopmap::apps
