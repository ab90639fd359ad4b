// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/test/room_rawlog.h"

#include <coopmap/core/trajectory.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/to_observation.h>
#include <coopmap/io/tum.h>
#include <mrpt/obs/CObservationOdometry.h>

#include <random>

#include "coopmap/test/room2d.h"

namespace coopmap::test {
namespace fs = std::filesystem;
using mrpt::poses::CPose2D;

void writeRoomRawlog(const fs::path& rawlog,
                     const fs::path& gt_tum,
                     const std::vector<CPose2D>& path,
                     unsigned seed) {
    std::mt19937 rng(seed);
    const auto world = coopmap::test::room2d();
    coopmap::io::RawlogWriter w(rawlog);
    coopmap::core::Trajectory gt;
    CPose2D odom;
    for (std::size_t i = 0; i < path.size(); ++i) {
        const double t = 1000.0 + 0.1 * static_cast<double>(i);
        if (i > 0) {
            const CPose2D inc = path[i] - path[i - 1];
            odom = odom + CPose2D(inc.x() * 1.03, inc.y(), inc.phi() + 0.005);
        }
        auto o = mrpt::obs::CObservationOdometry::Create();
        o->timestamp = mrpt::Clock::fromDouble(t - 0.001);
        o->sensorLabel = "ODOMETRY";
        o->odometry = odom;
        w.write(*o);
        auto scan = coopmap::test::castScan2d(world, path[i], 0.01, rng);
        scan.timestamp = t;
        scan.sensor_label = "LASER";
        w.write(*coopmap::io::toObservation(scan));
        gt.push_back(t, mrpt::poses::CPose3D(path[i] - path[0]));
    }
    w.commit();
    coopmap::io::saveTum(gt_tum, gt);
}
}  // namespace coopmap::test
