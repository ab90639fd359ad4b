// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/params.h"

namespace coopmap::merge {
using core::require;

void MergeParams::validate() const {
    require(neighbourhood >= 0, "neighbourhood", neighbourhood, "must be >= 0");
    require(max_pairs >= 1, "max_pairs", max_pairs, "must be >= 1");
    require(accept_score > 0, "accept_score", accept_score, "must be > 0");
    require(consistency_translation > 0,
            "consistency_translation",
            consistency_translation,
            "must be > 0");
    require(consistency_rotation > 0,
            "consistency_rotation",
            consistency_rotation * 180 / M_PI,
            "must be > 0");
    require(map_voxel > 0, "map_voxel", map_voxel, "must be > 0");
}

}  // namespace coopmap::merge
