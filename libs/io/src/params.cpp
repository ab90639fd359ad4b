// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/params.h"

namespace coopmap::io {
using core::require;

void Vlp16Params::validate() const {
    require(min_range >= 0, "min_range", min_range, "must be >= 0");
    require(max_range > min_range, "max_range", max_range, "must be above min_range");
    require(keep_strongest || keep_last,
            "keep_strongest",
            keep_strongest,
            "keep_strongest and keep_last cannot both be false");
}

vlp16::DecodeOptions Vlp16Params::decodeOptions() const {
    return {.min_range = min_range,
            .max_range = max_range,
            .keep_strongest = keep_strongest,
            .keep_last = keep_last};
}

vlp16::Calibration Vlp16Params::calibration() const {
    return vertical_offsets ? vlp16::Calibration::vlp16() : vlp16::Calibration::vlp16Nominal();
}

void CarmenParams::validate() const {
    require(no_return_range >= 0, "no_return_range", no_return_range, "must be >= 0");
    require(aperture_deg > 0 && aperture_deg <= 360,
            "aperture_deg",
            aperture_deg,
            "must be in (0, 360]");
    require(!laser_label.empty(), "laser_label", laser_label, "must not be empty");
    require(reverse_min_speed >= 0, "reverse_min_speed", reverse_min_speed, "must be >= 0");
}

}  // namespace coopmap::io
