// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/to_observation.h"

#include <cmath>
#include <stdexcept>

namespace coopmap::io {

mrpt::obs::CObservation2DRangeScan::Ptr toObservation(const core::ScanFrame& scan) {
    if (std::abs(scan.angle_start + 0.5 * scan.aperture) > 1e-6)
        throw std::invalid_argument("toObservation: scan beams not centred on the sensor x axis");
    auto obs = mrpt::obs::CObservation2DRangeScan::Create();
    obs->timestamp = mrpt::Clock::fromDouble(scan.timestamp);
    obs->sensorLabel = scan.sensor_label;
    obs->sensorPose = scan.T_robot_sensor;
    obs->aperture = static_cast<float>(scan.aperture);
    obs->rightToLeft = true;
    obs->maxRange = static_cast<float>(scan.max_range);
    obs->resizeScan(scan.ranges.size());
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
        obs->setScanRange(i, scan.ranges[i]);
        obs->setScanRangeValidity(i,
                                  i < scan.valid.size() ? static_cast<bool>(scan.valid[i]) : true);
    }
    return obs;
}

}  // namespace coopmap::io
