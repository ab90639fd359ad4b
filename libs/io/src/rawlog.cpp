// SPDX-License-Identifier: BSD-3-Clause
// Why not CRawlog::getActionObservationPairOrObservation: in MRPT 2.5.8 it catches every exception
// (a truncated or corrupt object), prints it to stderr and returns false, so a damaged file looks
// like a clean end of file. We run the ReadObject loop ourselves and tell the two apart.
#include "coopmap/io/rawlog.h"

#include <coopmap/io/velodyne_obs.h>
#include <mrpt/core/exceptions.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/registerAllClasses.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/obs/registerAllClasses.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <queue>
#include <stdexcept>

namespace coopmap::io {

using namespace mrpt::obs;

void registerMrptClasses() {
    static std::once_flag once;
    std::call_once(once, [] {
        mrpt::obs::registerAllClasses_mrpt_obs();
        mrpt::maps::registerAllClasses_mrpt_maps();
    });
}

// ---------------------------------------------------------------------------------------------
struct RawlogWriter::Impl {
    std::filesystem::path path, tmp;
    mrpt::io::CFileGZOutputStream out;
    bool committed = false;
};

RawlogWriter::RawlogWriter(const std::filesystem::path& path, int compress_level)
    : impl_(std::make_unique<Impl>()) {
    registerMrptClasses();
    impl_->path = path;
    impl_->tmp = path;
    impl_->tmp += ".tmp";
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    if (!impl_->out.open(impl_->tmp.string(), compress_level))
        throw std::runtime_error(path.string() + ": cannot create");
}

RawlogWriter::~RawlogWriter() {
    if (!impl_->committed) {
        impl_->out.close();
        std::error_code ec;
        std::filesystem::remove(impl_->tmp, ec);
    }
}

void RawlogWriter::write(const mrpt::serialization::CSerializable& object) {
    auto a = mrpt::serialization::archiveFrom(impl_->out);
    a << object;
    ++count_;
}

void RawlogWriter::commit() {
    impl_->out.close();
    std::filesystem::rename(impl_->tmp, impl_->path);
    impl_->committed = true;
}

// ---------------------------------------------------------------------------------------------
namespace {

/// "mrpt::obs::CObservationIMU" -> "CObservationIMU".
std::string shortClassName(const mrpt::rtti::CObject& o) {
    const std::string n = o.GetRuntimeClass()->className;
    const auto k = n.rfind("::");
    return k == std::string::npos ? n : n.substr(k + 2);
}

core::ScanFrame toScan(const CObservation2DRangeScan& o) {
    core::ScanFrame s;
    s.timestamp = mrpt::Clock::toDouble(o.timestamp);
    s.sensor_label = o.sensorLabel;
    s.T_robot_sensor = o.sensorPose;
    s.aperture = o.aperture;
    s.angle_start = -0.5 * o.aperture;
    s.max_range = o.maxRange;
    const std::size_t n = o.getScanSize();
    s.ranges.resize(n);
    s.valid.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        // Beams counter-clockwise: a left-to-right scanner is read backwards.
        const std::size_t j = o.rightToLeft ? i : n - 1 - i;
        s.ranges[i] = o.getScanRange(j);
        s.valid[i] = o.getScanRangeValidity(j);
    }
    return s;
}

core::ImuSample toImu(const CObservationIMU& o) {
    core::ImuSample s;
    s.timestamp = mrpt::Clock::toDouble(o.timestamp);
    s.T_robot_imu = o.sensorPose;
    const auto& m = o.rawMeasurements;
    s.gyro = {m[IMU_WX], m[IMU_WY], m[IMU_WZ]};
    s.accel = {m[IMU_X_ACC], m[IMU_Y_ACC], m[IMU_Z_ACC]};
    if (o.has(IMU_ORI_QUAT_W) && o.has(IMU_ORI_QUAT_X))
        s.orientation = Eigen::Vector4d(
            m[IMU_ORI_QUAT_X], m[IMU_ORI_QUAT_Y], m[IMU_ORI_QUAT_Z], m[IMU_ORI_QUAT_W]);
    return s;
}

core::LidarFrame toFrame(const CObservationPointCloud& o) {
    core::LidarFrame f;
    f.timestamp = mrpt::Clock::toDouble(o.timestamp);
    f.sensor_label = o.sensorLabel;
    f.T_robot_sensor = o.sensorPose;
    f.num_rings = 0;  // unorganised cloud: ring unknown
    if (!o.pointcloud) return f;
    const auto& pc = *o.pointcloud;
    const auto& xs = pc.getPointsBufferRef_x();
    const auto& ys = pc.getPointsBufferRef_y();
    const auto& zs = pc.getPointsBufferRef_z();
    const auto* xyzi = dynamic_cast<const mrpt::maps::CPointsMapXYZI*>(&pc);
    f.points.resize(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) {
        auto& p = f.points[i];
        p.x = xs[i];
        p.y = ys[i];
        p.z = zs[i];
        if (xyzi) p.intensity = xyzi->getPointIntensity_fast(i);
    }
    return f;
}

core::LidarFrame toFrame(const CObservationRotatingScan& o) {
    core::LidarFrame f;
    f.timestamp = mrpt::Clock::toDouble(o.timestamp);
    f.sensor_label = o.sensorLabel;
    f.T_robot_sensor = o.sensorPose;
    f.num_rings = o.rowCount;
    if (o.rowCount == 0 || o.columnCount == 0) return f;
    // The observation does not store the beams' elevations; rows are the VLP-16 channels when it
    // came from a Velodyne (MRPT's fromVelodyne), which is the only 16-row case we accept.
    if (o.rowCount != vlp16::kChannels)
        throw std::runtime_error("CObservationRotatingScan with " + std::to_string(o.rowCount) +
                                 " rows (lidarModel '" + o.lidarModel +
                                 "'): beam elevations unknown");
    const auto cal = vlp16::Calibration::vlp16();
    const auto ring = cal.rings();
    const double cols = o.columnCount > 1 ? o.columnCount - 1 : 1;
    const bool has_i = o.intensityImage.rows() == o.rangeImage.rows() &&
                       o.intensityImage.cols() == o.rangeImage.cols();
    for (int r = 0; r < o.rowCount; ++r)
        for (int c = 0; c < o.columnCount; ++c) {
            const auto raw = o.rangeImage(r, c);
            if (raw == 0) continue;
            const double range = raw * o.rangeResolution;
            const double a = o.startAzimuth + o.azimuthSpan * c / cols;  // >0 span: CCW
            const double el = cal.elevation[r];
            core::LidarPoint p;
            p.x = static_cast<float>(range * std::cos(el) * std::cos(a));
            p.y = static_cast<float>(range * std::cos(el) * std::sin(a));
            p.z = static_cast<float>(range * std::sin(el));
            p.intensity = has_i ? o.intensityImage(r, c) : 0.0f;
            p.time = static_cast<float>(o.sweepDuration * c / cols);
            p.ring = ring[static_cast<std::size_t>(r)];
            f.points.push_back(p);
        }
    return f;
}

}  // namespace

std::optional<SampleData> toSample(const CObservation& obs, const RawlogReadOptions& options) {
    if (const auto* v = dynamic_cast<const CObservationVelodyneScan*>(&obs))
        return toLidarFrame(*v, options.calibration, options.decode);
    if (const auto* s = dynamic_cast<const CObservation2DRangeScan*>(&obs)) return toScan(*s);
    if (const auto* i = dynamic_cast<const CObservationIMU*>(&obs)) return toImu(*i);
    if (const auto* o = dynamic_cast<const CObservationOdometry*>(&obs)) {
        return core::OdometrySample{mrpt::Clock::toDouble(o->timestamp), o->odometry};
    }
    if (const auto* p = dynamic_cast<const CObservationPointCloud*>(&obs)) return toFrame(*p);
    if (const auto* r = dynamic_cast<const CObservationRotatingScan*>(&obs)) return toFrame(*r);
    return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
struct RawlogReader::Impl {
    std::filesystem::path path;
    RawlogReadOptions options;
    mrpt::io::CFileGZInputStream in;
    std::deque<CObservation::Ptr> pending;  // from one sensory frame / action collection
    mrpt::poses::CPose2D odom;              // accumulated odometry actions
    std::size_t objects = 0;
    std::size_t seq = 0;
    bool eof = false;
    std::map<std::string, std::size_t> skipped_map;
    std::vector<std::pair<std::string, std::size_t>> skipped;

    struct Queued {
        double t;
        std::size_t seq;
        std::shared_ptr<Sample> s;
        bool operator>(const Queued& o) const { return t != o.t ? t > o.t : seq > o.seq; }
    };
    std::priority_queue<Queued, std::vector<Queued>, std::greater<>> heap;

    [[noreturn]] void fail(std::uint64_t at, const std::string& what) const {
        throw std::runtime_error(path.string() + ": byte " + std::to_string(at) +
                                 " (uncompressed): " + what);
    }

    /// Reads objects until observations are pending or the file ends.
    void fill() {
        while (pending.empty() && !eof) {
            const std::uint64_t at = in.getPosition();
            mrpt::serialization::CSerializable::Ptr obj;
            try {
                auto a = mrpt::serialization::archiveFrom(in);
                obj = a.ReadObject();
            } catch (const mrpt::serialization::CExceptionEOF&) {
                if (in.getPosition() != at) fail(at, "truncated object (unexpected end of file)");
                eof = true;
                return;
            } catch (const std::exception& e) {
                std::string msg = mrpt::exception_to_str(e);
                if (msg.size() > 300) msg.resize(300);
                fail(at, "corrupt object: " + msg);
            }
            ++objects;
            if (!obj) continue;
            if (auto o = std::dynamic_pointer_cast<CObservation>(obj)) {
                pending.push_back(o);
            } else if (auto sf = std::dynamic_pointer_cast<CSensoryFrame>(obj)) {
                for (const auto& o : *sf) pending.push_back(o);
            } else if (auto ac = std::dynamic_pointer_cast<CActionCollection>(obj)) {
                for (const auto& act : *ac) {
                    const auto* m = dynamic_cast<const CActionRobotMovement2D*>(act.get());
                    if (!m) continue;
                    odom = odom + m->rawOdometryIncrementReading;
                    auto o = CObservationOdometry::Create();
                    o->timestamp = m->timestamp;
                    o->sensorLabel = "odometry";
                    o->odometry = odom;
                    pending.push_back(o);
                }
            } else {
                fail(at,
                     std::string("unexpected object of class ") + shortClassName(*obj) +
                         " in a rawlog");
            }
        }
    }

    CObservation::Ptr nextObs() {
        fill();
        if (pending.empty()) return {};
        auto o = pending.front();
        pending.pop_front();
        return o;
    }
};

RawlogReader::RawlogReader(const std::filesystem::path& path, RawlogReadOptions options)
    : impl_(std::make_unique<Impl>()) {
    registerMrptClasses();
    impl_->path = path;
    impl_->options = std::move(options);
    if (!std::filesystem::is_regular_file(path))
        throw std::runtime_error(path.string() + ": no such file");
    // An empty file (an interrupted copy or split) would otherwise read as a rawlog without
    // observations, and the job would say "no 2D laser scans or LiDAR turns".
    if (std::filesystem::file_size(path) == 0)
        throw std::runtime_error(path.string() + ": empty file (0 bytes), not a rawlog");
    if (!impl_->in.open(path.string())) throw std::runtime_error(path.string() + ": cannot open");
}

RawlogReader::~RawlogReader() = default;

CObservation::Ptr RawlogReader::nextObservation() { return impl_->nextObs(); }

std::optional<Sample> RawlogReader::next() {
    auto& m = *impl_;
    const std::size_t window = std::max<std::size_t>(m.options.reorder_window, 1);
    while (m.heap.size() < window) {
        const auto o = m.nextObs();
        if (!o) break;
        const auto& labels = m.options.labels;
        const std::string label = o->sensorLabel;
        if (!labels.empty() && std::find(labels.begin(), labels.end(), label) == labels.end())
            continue;
        std::optional<SampleData> d;
        try {
            d = toSample(*o, m.options);
        } catch (const std::exception& e) {
            throw std::runtime_error(m.path.string() + ": observation '" + label + "' (" +
                                     shortClassName(*o) + "): " + e.what());
        }
        if (!d) {
            ++m.skipped_map[shortClassName(*o)];
            continue;
        }
        auto s = std::make_shared<Sample>();
        s->timestamp = mrpt::Clock::toDouble(o->timestamp);
        s->sensor_label = label;
        s->mrpt_class = shortClassName(*o);
        s->data = std::move(*d);
        m.heap.push({s->timestamp, m.seq++, std::move(s)});
    }
    if (m.heap.empty()) return std::nullopt;
    auto top = m.heap.top();
    m.heap.pop();
    return std::move(*top.s);
}

const std::vector<std::pair<std::string, std::size_t>>& RawlogReader::skipped() const {
    impl_->skipped.assign(impl_->skipped_map.begin(), impl_->skipped_map.end());
    return impl_->skipped;
}

std::size_t RawlogReader::objectsRead() const { return impl_->objects; }

}  // namespace coopmap::io
