// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/kitti.h"

#include <coopmap/io/rawlog.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace coopmap::io {
namespace fs = std::filesystem;
namespace {

std::vector<fs::path> binFiles(const fs::path& d) {
    std::vector<fs::path> out;
    if (!fs::is_directory(d)) return out;
    for (const auto& e : fs::directory_iterator(d))
        if (e.is_regular_file() && e.path().extension() == ".bin") out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

/// "2011-09-26 13:02:25.964389445" (UTC) -> UNIX seconds; nullopt if not that form.
std::optional<double> parseDateTime(const std::string& s) {
    int Y, M, D, h, m;
    double sec;
    if (std::sscanf(s.c_str(), "%d-%d-%d %d:%d:%lf", &Y, &M, &D, &h, &m, &sec) != 6)
        return std::nullopt;
    std::tm tm{};
    tm.tm_year = Y - 1900;
    tm.tm_mon = M - 1;
    tm.tm_mday = D;
    tm.tm_hour = h;
    tm.tm_min = m;
    return static_cast<double>(timegm(&tm)) + sec;
}

std::vector<double> readStamps(const fs::path& p) {
    std::ifstream f(p);
    if (!f) throw std::runtime_error(p.string() + ": cannot open");
    std::vector<double> t;
    std::string line;
    std::size_t n = 0;
    while (std::getline(f, line)) {
        ++n;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        if (auto dt = parseDateTime(line)) {
            t.push_back(*dt);
            continue;
        }
        char* end = nullptr;
        const double v = std::strtod(line.c_str(), &end);
        if (end == line.c_str())
            throw std::runtime_error(p.string() + ":" + std::to_string(n) + ": not a timestamp");
        t.push_back(v);
    }
    return t;
}

}  // namespace

KittiReport convertKitti(const fs::path& dir,
                         const fs::path& out,
                         const KittiOptions& options,
                         const core::ProgressFn& progress) {
    KittiReport rep;
    std::vector<fs::path> bins;
    for (const auto& d : {dir, dir / "velodyne", dir / "velodyne_points" / "data"}) {
        bins = binFiles(d);
        if (!bins.empty()) {
            rep.bin_dir = d;
            break;
        }
    }
    if (bins.empty()) throw std::runtime_error(dir.string() + ": no .bin LiDAR frames found");
    for (const auto& d : {rep.bin_dir, rep.bin_dir.parent_path(), dir})
        for (const char* name : {"times.txt", "timestamps.txt"})
            if (rep.timestamps.empty() && fs::is_regular_file(d / name)) rep.timestamps = d / name;
    if (rep.timestamps.empty())
        throw std::runtime_error(dir.string() + ": no times.txt or timestamps.txt for the frames");
    const auto stamps = readStamps(rep.timestamps);
    if (stamps.size() != bins.size())
        throw std::runtime_error(rep.timestamps.string() + ": " + std::to_string(stamps.size()) +
                                 " stamps for " + std::to_string(bins.size()) + " .bin frames");

    std::vector<mrpt::obs::CObservationIMU::Ptr> imu;
    if (!options.imu_csv.empty()) {
        std::ifstream f(options.imu_csv);
        if (!f) throw std::runtime_error(options.imu_csv.string() + ": cannot open");
        std::string line;
        std::size_t n = 0;
        while (std::getline(f, line)) {
            ++n;
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            std::replace(line.begin(), line.end(), ',', ' ');
            std::istringstream is(line);
            std::vector<double> v;
            double x;
            while (is >> x) v.push_back(x);
            if (v.empty() && n == 1) continue;  // header
            if (v.size() != 7 && v.size() != 11)
                throw std::runtime_error(options.imu_csv.string() + ":" + std::to_string(n) +
                                         ": expected t,wx,wy,wz,ax,ay,az[,qx,qy,qz,qw]");
            auto o = mrpt::obs::CObservationIMU::Create();
            o->timestamp = mrpt::Clock::fromDouble(v[0] + options.time_offset);
            o->sensorLabel = options.imu_label;
            o->sensorPose = options.T_robot_imu;
            using namespace mrpt::obs;
            o->set(IMU_WX, v[1]);
            o->set(IMU_WY, v[2]);
            o->set(IMU_WZ, v[3]);
            o->set(IMU_X_ACC, v[4]);
            o->set(IMU_Y_ACC, v[5]);
            o->set(IMU_Z_ACC, v[6]);
            if (v.size() == 11) {
                o->set(IMU_ORI_QUAT_X, v[7]);
                o->set(IMU_ORI_QUAT_Y, v[8]);
                o->set(IMU_ORI_QUAT_Z, v[9]);
                o->set(IMU_ORI_QUAT_W, v[10]);
            }
            imu.push_back(o);
        }
        std::stable_sort(imu.begin(), imu.end(), [](const auto& a, const auto& b) {
            return a->timestamp < b->timestamp;
        });
    }

    RawlogWriter w(out);
    std::size_t next_imu = 0;
    std::vector<float> buf;
    for (std::size_t i = 0; i < bins.size(); ++i) {
        std::ifstream f(bins[i], std::ios::binary);
        const auto size = fs::file_size(bins[i]);
        if (!f || size % 16 != 0)
            throw std::runtime_error(bins[i].string() + ": not a float32 x,y,z,i file (" +
                                     std::to_string(size) + " bytes)");
        buf.resize(size / 4);
        f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(size));
        const double t = stamps[i] + options.time_offset;
        if (!(t > 0))
            throw std::runtime_error(rep.timestamps.string() + ":" + std::to_string(i + 1) +
                                     ": stamp " + std::to_string(t) +
                                     " is not a valid MRPT time (give a time offset)");
        for (; next_imu < imu.size() && mrpt::Clock::toDouble(imu[next_imu]->timestamp) <= t;
             ++next_imu) {
            w.write(*imu[next_imu]);
            ++rep.imu;
        }
        auto pc = mrpt::maps::CPointsMapXYZI::Create();
        pc->reserve(buf.size() / 4);
        for (std::size_t k = 0; k + 3 < buf.size(); k += 4) {
            pc->insertPointFast(buf[k], buf[k + 1], buf[k + 2]);
            pc->setPointIntensity(pc->size() - 1, buf[k + 3]);
        }
        auto obs = mrpt::obs::CObservationPointCloud::Create();
        obs->timestamp = mrpt::Clock::fromDouble(t);
        obs->sensorLabel = options.lidar_label;
        obs->sensorPose = options.T_robot_lidar;
        obs->pointcloud = pc;
        rep.points += pc->size();
        w.write(*obs);
        ++rep.frames;
        core::report(progress, i + 1, bins.size(), "KITTI frames");
    }
    for (; next_imu < imu.size(); ++next_imu, ++rep.imu) w.write(*imu[next_imu]);
    w.commit();
    return rep;
}

}  // namespace coopmap::io
