// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/keyframe_source.h"

#include <coopmap/io/rawlog.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CSensoryFrame.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

namespace coopmap::apps {
namespace fs = std::filesystem;

namespace {
KeyframeSourceInfo fromLocalMap(const fs::path& dir,
                                int keyframe_every,
                                const std::function<void(core::Keyframe&&)>& fn) {
    const fs::path file = dir / "keyframes.simplemap";
    if (!fs::exists(file))
        throw std::runtime_error(file.string() + ": missing (run `coopmap localmap` first)");
    KeyframeSourceInfo info;
    info.kind = "localmap";
    info.keyframe_every = keyframe_every;
    if (std::ifstream st(dir / "stats.json"); st) {
        try {
            const auto j = nlohmann::json::parse(st);
            if (j.contains("keyframe_every")) info.keyframe_every = j["keyframe_every"].get<int>();
        } catch (const std::exception& e) {
            throw std::runtime_error((dir / "stats.json").string() + ": " + e.what());
        }
    }
    io::registerMrptClasses();
    mrpt::maps::CSimpleMap sm;
    bool ok = false;
    try {
        ok = sm.loadFromFile(file.string());
    } catch (const std::exception&) {
        ok = false;
    }
    if (!ok)
        throw std::runtime_error(file.string() + ": cannot read (truncated or not a simplemap)");
    if (sm.size() == 0) throw std::runtime_error(file.string() + ": no keyframes");
    for (std::size_t k = 0; k < sm.size(); ++k) {
        const auto& [pose, sf] = sm.get(k);
        std::optional<io::SampleData> data;
        for (const auto& obs : *sf) {
            if (!obs) continue;
            data = io::toSample(*obs);
            if (data && (std::holds_alternative<core::ScanFrame>(*data) ||
                         std::holds_alternative<core::LidarFrame>(*data)))
                break;
            data.reset();
        }
        if (!data)
            throw std::runtime_error(file.string() + ": keyframe " + std::to_string(k) +
                                     " holds no laser scan or LiDAR frame");
        core::Keyframe kf;
        kf.index = static_cast<int>(k);
        kf.frame_index = static_cast<int>(k) * info.keyframe_every;
        mrpt::poses::CPose3D T_robot_sensor;
        if (const auto* scan = std::get_if<core::ScanFrame>(&*data)) {
            kf.timestamp = scan->timestamp;
            T_robot_sensor = scan->T_robot_sensor;
            kf.data = std::move(*scan);
        } else {
            auto& lf = std::get<core::LidarFrame>(*data);
            kf.timestamp = lf.timestamp;
            T_robot_sensor = lf.T_robot_sensor;
            kf.data = std::move(lf);
        }
        if (pose) kf.T_map_sensor = pose->getMeanVal() + T_robot_sensor;
        ++info.keyframes;
        fn(std::move(kf));
    }
    return info;
}

KeyframeSourceInfo fromRawlog(const fs::path& file,
                              int keyframe_every,
                              const std::function<void(core::Keyframe&&)>& fn) {
    KeyframeSourceInfo info;
    info.kind = "rawlog";
    info.keyframe_every = keyframe_every;
    io::RawlogReader reader(file);
    while (auto s = reader.next()) {
        const bool lidar = std::holds_alternative<core::LidarFrame>(s->data);
        if (!lidar && !std::holds_alternative<core::ScanFrame>(s->data)) continue;
        if (info.sensor_label.empty()) info.sensor_label = s->sensor_label;
        if (s->sensor_label != info.sensor_label) continue;
        const std::size_t i = info.frames++;
        if (i % static_cast<std::size_t>(keyframe_every) != 0) continue;
        core::Keyframe kf;
        kf.index = static_cast<int>(i / static_cast<std::size_t>(keyframe_every));
        kf.frame_index = static_cast<int>(i);
        kf.timestamp = s->timestamp;
        if (lidar) {
            auto& lf = std::get<core::LidarFrame>(s->data);
            kf.timestamp = lf.timestamp;
            kf.data = std::move(lf);
        } else {
            auto& sc = std::get<core::ScanFrame>(s->data);
            kf.timestamp = sc.timestamp;
            kf.data = std::move(sc);
        }
        ++info.keyframes;
        fn(std::move(kf));
    }
    if (info.keyframes == 0)
        throw std::runtime_error(file.string() + ": no LiDAR frames or laser scans in this rawlog");
    return info;
}
}  // namespace

KeyframeSourceInfo forEachKeyframe(const fs::path& input,
                                   int keyframe_every,
                                   const std::function<void(core::Keyframe&&)>& fn) {
    if (keyframe_every < 1)
        throw std::runtime_error("keyframe_every must be >= 1 (got " +
                                 std::to_string(keyframe_every) + ")");
    if (fs::is_directory(input)) return fromLocalMap(input, keyframe_every, fn);
    if (!fs::exists(input))
        throw std::runtime_error(input.string() + ": no such file or local-map folder");
    return fromRawlog(input, keyframe_every, fn);
}

std::string recordingName(const fs::path& input) {
    if (!fs::is_directory(input)) return input.filename().string();
    std::ifstream st(input / "stats.json");
    if (!st) return {};
    try {
        const auto j = nlohmann::json::parse(st);
        if (j.contains("input")) return fs::path(j["input"].get<std::string>()).filename().string();
    } catch (const std::exception&) {
    }
    return {};
}

}  // namespace coopmap::apps
