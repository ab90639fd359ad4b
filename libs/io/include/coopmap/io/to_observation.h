// SPDX-License-Identifier: BSD-3-Clause
// coopmap frames back to MRPT observations (for simplemaps and rawlogs written by coopmap).
#pragma once

#include <coopmap/core/scan_frame.h>
#include <mrpt/obs/CObservation2DRangeScan.h>

namespace coopmap::io {

/// The scan as a CObservation2DRangeScan (right to left, same validity, sensor pose and time).
/// Throws std::invalid_argument if the beams are not spread symmetrically about the sensor's x
/// axis, which CObservation2DRangeScan cannot express.
[[nodiscard]] mrpt::obs::CObservation2DRangeScan::Ptr toObservation(const core::ScanFrame& scan);

}  // namespace coopmap::io
