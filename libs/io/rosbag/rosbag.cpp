// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/rosbag.h"

#include <stdexcept>

#ifdef COOPMAP_HAVE_ROSBAG
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/poses/CPose3DQuat.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#endif

namespace coopmap::io {

#ifndef COOPMAP_HAVE_ROSBAG
bool haveRosbag() { return false; }
BagReport convertBag(const std::filesystem::path& in,
                     const std::filesystem::path&,
                     const BagOptions&,
                     const core::ProgressFn&) {
    throw std::runtime_error(in.string() + ": this coopmap was built without ROS bag support");
}
std::vector<BagTopicSummary> summarizeBag(const std::filesystem::path& in) {
    throw std::runtime_error(in.string() + ": this coopmap was built without ROS bag support");
}
#else
bool haveRosbag() { return true; }

namespace {
using mrpt::poses::CPose3D;

struct Field {
    int offset = -1;
    std::uint8_t type = 0;
    [[nodiscard]] bool ok() const { return offset >= 0; }
};

double readField(const std::uint8_t* p, std::uint8_t type) {
    using sensor_msgs::PointField;
    switch (type) {
        case PointField::INT8: {
            std::int8_t v;
            std::memcpy(&v, p, 1);
            return v;
        }
        case PointField::UINT8:
            return *p;
        case PointField::INT16: {
            std::int16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        case PointField::UINT16: {
            std::uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        case PointField::INT32: {
            std::int32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case PointField::UINT32: {
            std::uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case PointField::FLOAT32: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case PointField::FLOAT64: {
            double v;
            std::memcpy(&v, p, 8);
            return v;
        }
        default:
            return std::numeric_limits<double>::quiet_NaN();
    }
}

Field findField(const sensor_msgs::PointCloud2& m, std::initializer_list<const char*> names) {
    for (const char* n : names)
        for (const auto& f : m.fields)
            if (f.name == n && f.count >= 1) return {static_cast<int>(f.offset), f.datatype};
    return {};
}

CPose3D toPose(const geometry_msgs::Transform& t) {
    mrpt::math::CQuaternionDouble q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
    q.normalize();
    return CPose3D(mrpt::poses::CPose3DQuat(t.translation.x, t.translation.y, t.translation.z, q));
}

/// T_base_frame through the static transforms (child -> parent chains).
std::optional<CPose3D> lookup(const std::map<std::string, std::pair<std::string, CPose3D>>& tf,
                              const std::string& base,
                              std::string frame) {
    auto strip = [](std::string s) { return !s.empty() && s[0] == '/' ? s.substr(1) : s; };
    frame = strip(frame);
    const std::string b = strip(base);
    CPose3D T;  // T_frame_current... accumulated as T_parent_frame compositions
    for (int depth = 0; depth < 32; ++depth) {
        if (frame == b) return T;
        const auto it = tf.find(frame);
        if (it == tf.end()) return std::nullopt;
        T = it->second.second + T;  // T_parent_child (+) T_child_sensor
        frame = strip(it->second.first);
    }
    return std::nullopt;
}

std::string pick(const std::map<std::string, std::string>& topics,
                 const std::string& type,
                 const std::string& requested,
                 std::initializer_list<const char*> defaults,
                 const std::filesystem::path& in) {
    if (!requested.empty()) {
        const auto it = topics.find(requested);
        if (it == topics.end() || it->second != type) {
            std::string all;
            for (const auto& [t, ty] : topics) all += " " + t + " (" + ty + ")";
            throw std::runtime_error(in.string() + ": no " + type + " topic '" + requested +
                                     "' in the bag; it has:" + (all.empty() ? " nothing" : all));
        }
        return requested;
    }
    for (const char* d : defaults) {
        const auto it = topics.find(d);
        if (it != topics.end() && it->second == type) return d;
    }
    for (const auto& [t, ty] : topics)
        if (ty == type) return t;
    return "";
}
}  // namespace

BagReport convertBag(const std::filesystem::path& in,
                     const std::filesystem::path& out,
                     const BagOptions& options,
                     const core::ProgressFn& progress) {
    BagReport rep;
    try {
        rosbag::Bag bag(in.string(), rosbag::bagmode::Read);
        std::map<std::string, std::string> topics;
        {
            rosbag::View all(bag);
            for (const auto* c : all.getConnections()) topics[c->topic] = c->datatype;
        }
        rep.lidar_topic = pick(topics,
                               "sensor_msgs/PointCloud2",
                               options.lidar_topic,
                               {"/velodyne_points",
                                "/points_raw",
                                "/os_cloud_node/points",
                                "/ouster/points",
                                "/rslidar_points",
                                "/lidar/points"},
                               in);
        rep.imu_topic = pick(topics,
                             "sensor_msgs/Imu",
                             options.imu_topic,
                             {"/imu/data", "/imu", "/imu_raw", "/imu/data_raw"},
                             in);
        if (rep.lidar_topic.empty() && rep.imu_topic.empty())
            throw std::runtime_error(in.string() +
                                     ": no sensor_msgs/PointCloud2 or sensor_msgs/Imu topic");

        std::map<std::string, std::pair<std::string, CPose3D>> tf;
        if (topics.count("/tf_static")) {
            rosbag::View v(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf_static"}));
            for (const auto& m : v)
                if (auto t = m.instantiate<tf2_msgs::TFMessage>())
                    for (const auto& x : t->transforms) {
                        std::string child = x.child_frame_id;
                        if (!child.empty() && child[0] == '/') child.erase(0, 1);
                        tf[child] = {x.header.frame_id, toPose(x.transform)};
                    }
        }
        std::map<std::string, CPose3D> pose_cache;
        auto sensorPose = [&](const std::string& frame, bool& found) {
            const auto p = lookup(tf, options.base_frame, frame);
            found = p.has_value();
            return p.value_or(CPose3D());
        };

        // (Not RawlogWriter: this file is C++17, as the ROS 1 message headers need
        // std::allocator::rebind, which C++20 removed; coopmap's own headers are C++20.)
        std::filesystem::path tmp = out;
        tmp += ".tmp";
        if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
        struct Tmp {
            std::filesystem::path p;
            bool keep = false;
            ~Tmp() {
                std::error_code ec;
                if (!keep) std::filesystem::remove(p, ec);
            }
        } guard{tmp};
        mrpt::io::CFileGZOutputStream gz;
        if (!gz.open(tmp.string(), 1)) throw std::runtime_error(out.string() + ": cannot create");
        auto arch = mrpt::serialization::archiveFrom(gz);
        struct Writer {
            mrpt::serialization::CArchive& a;
            void write(const mrpt::serialization::CSerializable& o) { a << o; }
        } w{arch};
        std::vector<std::string> wanted;
        if (!rep.lidar_topic.empty()) wanted.push_back(rep.lidar_topic);
        if (!rep.imu_topic.empty()) wanted.push_back(rep.imu_topic);
        rosbag::View v(bag, rosbag::TopicQuery(wanted));
        std::size_t n = 0;
        for (const auto& m : v) {
            if (m.getTopic() == rep.lidar_topic) {
                const auto pc = m.instantiate<sensor_msgs::PointCloud2>();
                if (!pc) continue;
                if (pc->is_bigendian)
                    throw std::runtime_error(in.string() +
                                             ": big-endian PointCloud2 is not supported");
                const Field fx = findField(*pc, {"x"}), fy = findField(*pc, {"y"}),
                            fz = findField(*pc, {"z"});
                if (!fx.ok() || !fy.ok() || !fz.ok())
                    throw std::runtime_error(in.string() + ": " + rep.lidar_topic +
                                             ": PointCloud2 without x, y, z");
                const Field fi = findField(*pc, {"intensity", "reflectivity", "i"});
                const Field fr = findField(*pc, {"ring", "channel", "laser_id"});
                const Field ft = findField(*pc, {"time", "t", "offset_time", "timestamp"});
                const double stamp = pc->header.stamp.toSec();
                const std::size_t count = static_cast<std::size_t>(pc->width) * pc->height;
                if (pc->data.size() < count * pc->point_step)
                    throw std::runtime_error(in.string() + ": " + rep.lidar_topic +
                                             ": PointCloud2 data shorter than width x height");
                auto obs = mrpt::obs::CObservationVelodyneScan::Create();
                obs->sensorLabel = options.lidar_label;
                bool found = false;
                obs->sensorPose = sensorPose(pc->header.frame_id, found);
                rep.lidar_pose_from_tf = rep.lidar_pose_from_tf || found;
                auto& cloud = obs->point_cloud;
                cloud.reserve(count);
                double t_min = std::numeric_limits<double>::infinity();
                std::vector<double> abs_t;
                abs_t.reserve(count);
                for (std::size_t i = 0; i < count; ++i) {
                    const std::uint8_t* p = pc->data.data() + i * pc->point_step;
                    const double x = readField(p + fx.offset, fx.type),
                                 y = readField(p + fy.offset, fy.type),
                                 z = readField(p + fz.offset, fz.type);
                    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
                    cloud.x.push_back(static_cast<float>(x));
                    cloud.y.push_back(static_cast<float>(y));
                    cloud.z.push_back(static_cast<float>(z));
                    const double inten = fi.ok() ? readField(p + fi.offset, fi.type) : 0.0;
                    cloud.intensity.push_back(
                        static_cast<std::uint8_t>(std::clamp(std::lround(inten), 0L, 255L)));
                    cloud.laser_id.push_back(
                        fr.ok() ? static_cast<std::int16_t>(readField(p + fr.offset, fr.type))
                                : std::int16_t{-1});
                    double t = stamp;
                    if (ft.ok()) {
                        const double v = readField(p + ft.offset, ft.type);
                        const bool integer = ft.type != sensor_msgs::PointField::FLOAT32 &&
                                             ft.type != sensor_msgs::PointField::FLOAT64;
                        t = integer ? stamp + v * 1e-9 : (std::abs(v) > 1e6 ? v : stamp + v);
                    }
                    abs_t.push_back(t);
                    t_min = std::min(t_min, t);
                }
                if (!std::isfinite(t_min)) t_min = stamp;
                obs->timestamp = mrpt::Clock::fromDouble(t_min);
                obs->originalReceivedTimestamp = mrpt::Clock::fromDouble(stamp);
                cloud.timestamp.resize(abs_t.size());
                for (std::size_t i = 0; i < abs_t.size(); ++i)
                    cloud.timestamp[i] = mrpt::Clock::fromDouble(abs_t[i]);
                if (!fr.ok()) cloud.laser_id.clear();
                rep.points += cloud.size();
                w.write(*obs);
                ++rep.clouds;
            } else if (m.getTopic() == rep.imu_topic) {
                const auto imu = m.instantiate<sensor_msgs::Imu>();
                if (!imu) continue;
                using namespace mrpt::obs;
                auto o = CObservationIMU::Create();
                o->timestamp = mrpt::Clock::fromDouble(imu->header.stamp.toSec());
                o->sensorLabel = options.imu_label;
                bool found = false;
                o->sensorPose = sensorPose(imu->header.frame_id, found);
                rep.imu_pose_from_tf = rep.imu_pose_from_tf || found;
                o->set(IMU_WX, imu->angular_velocity.x);
                o->set(IMU_WY, imu->angular_velocity.y);
                o->set(IMU_WZ, imu->angular_velocity.z);
                o->set(IMU_X_ACC, imu->linear_acceleration.x);
                o->set(IMU_Y_ACC, imu->linear_acceleration.y);
                o->set(IMU_Z_ACC, imu->linear_acceleration.z);
                if (imu->orientation_covariance[0] != -1.0) {  // -1: no orientation (REP 145)
                    o->set(IMU_ORI_QUAT_X, imu->orientation.x);
                    o->set(IMU_ORI_QUAT_Y, imu->orientation.y);
                    o->set(IMU_ORI_QUAT_Z, imu->orientation.z);
                    o->set(IMU_ORI_QUAT_W, imu->orientation.w);
                }
                w.write(*o);
                ++rep.imu;
            }
            if (++n % 200 == 0) core::report(progress, n, v.size(), "bag messages");
        }
        if (!rep.lidar_topic.empty() && !rep.lidar_pose_from_tf)
            rep.notes.push_back("no /tf_static path from " + options.base_frame +
                                " to the LiDAR frame: identity sensor pose");
        if (!rep.imu_topic.empty() && !rep.imu_pose_from_tf)
            rep.notes.push_back("no /tf_static path from " + options.base_frame +
                                " to the IMU frame: identity sensor pose");
        gz.close();
        std::filesystem::rename(tmp, out);
        guard.keep = true;
    } catch (const rosbag::BagException& e) {
        throw std::runtime_error(in.string() + ": not a readable ROS 1 bag (" + e.what() + ")");
    } catch (const ros::Exception& e) {
        throw std::runtime_error(in.string() + ": corrupt ROS 1 bag (" + e.what() + ")");
    } catch (const std::runtime_error&) {
        throw;                           // ours, naming the file
    } catch (const std::exception& e) {  // e.g. bad_alloc on a corrupt length field
        throw std::runtime_error(in.string() + ": corrupt ROS 1 bag (" + e.what() + ")");
    }
    return rep;
}

std::vector<BagTopicSummary> summarizeBag(const std::filesystem::path& in) {
    std::vector<BagTopicSummary> out;
    try {
        rosbag::Bag bag(in.string(), rosbag::bagmode::Read);
        rosbag::View v(bag);
        std::map<std::string, std::size_t> index;
        std::map<std::string, std::vector<std::size_t>> points;
        for (const auto* c : v.getConnections())
            if (!index.count(c->topic)) {
                index[c->topic] = out.size();
                out.push_back({c->topic, c->datatype});
            }
        for (const auto& m : v) {
            auto& s = out[index[m.getTopic()]];
            const double t = m.getTime().toSec();
            if (s.count == 0) s.t_first = t;
            s.t_last = t;
            ++s.count;
            if (s.type == "sensor_msgs/PointCloud2")
                if (auto pc = m.instantiate<sensor_msgs::PointCloud2>())
                    points[s.topic].push_back(static_cast<std::size_t>(pc->width) * pc->height);
        }
        for (auto& [topic, p] : points) {
            std::sort(p.begin(), p.end());
            auto& s = out[index[topic]];
            s.points_min = p.front();
            s.points_max = p.back();
            s.points_median = p[p.size() / 2];
        }
    } catch (const rosbag::BagException& e) {
        throw std::runtime_error(in.string() + ": not a readable ROS 1 bag (" + e.what() + ")");
    } catch (const ros::Exception& e) {
        throw std::runtime_error(in.string() + ": corrupt ROS 1 bag (" + e.what() + ")");
    }
    return out;
}
#endif

}  // namespace coopmap::io
