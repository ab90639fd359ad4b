// SPDX-License-Identifier: BSD-3-Clause
// report.html of a merge: the figures of merge.json and the images, in one page.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace coopmap::apps {

/// Writes out_dir/report.html (atomically) from the contents of merge.json; images are linked by
/// their paths relative to out_dir (global_map.png, match_<a>_<b>/P_av.png, P_dv.png).
void writeReportHtml(const std::filesystem::path& out_dir, const nlohmann::ordered_json& merge);

}  // namespace coopmap::apps
