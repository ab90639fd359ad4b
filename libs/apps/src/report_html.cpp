// SPDX-License-Identifier: BSD-3-Clause
#include "report_html.h"

#include <coopmap/core/atomic_file.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace coopmap::apps {
namespace {

std::string escape(const std::string& s) {
    std::string out;
    for (const char c : s) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string num(const nlohmann::ordered_json& v, int precision = 3) {
    if (!v.is_number()) return "-";
    std::ostringstream os;
    os << std::setprecision(precision) << std::fixed << v.get<double>();
    return os.str();
}

std::string pose(const nlohmann::ordered_json& p) {
    if (!p.is_object()) return "-";
    return "x " + num(p["x"]) + " m, y " + num(p["y"]) + " m, z " + num(p.value("z", 0.0)) +
           " m, yaw " + num(p["yaw_deg"], 2) + "&deg;";
}

std::string edgeRow(const nlohmann::ordered_json& e, bool with_reason) {
    std::ostringstream os;
    const auto& c = e["covariance"];
    const auto sd = [&](int k) {
        const double v = c[static_cast<std::size_t>(k)][static_cast<std::size_t>(k)].get<double>();
        return std::sqrt(std::max(0.0, v));
    };
    os << "<tr><td>" << e["robots"][0].get<int>() << " &ndash; " << e["robots"][1].get<int>()
       << "</td><td>"
       << (e["best"].is_object() ? std::to_string(e["best"]["a"].get<int>()) + " / " +
                                       std::to_string(e["best"]["b"].get<int>())
                                 : "-")
       << "</td><td>" << e["pairs_used"].size() << " of " << e["pairs_checked"].get<std::size_t>()
       << "</td><td>" << num(e["score"], 4) << "</td><td>" << pose(e["T_a_b"]) << "</td><td>"
       << std::setprecision(3) << std::fixed << sd(0) * 100 << " cm, " << sd(1) * 100 << " cm, "
       << sd(2) * 180 / M_PI << "&deg;</td>";
    if (with_reason) os << "<td>" << escape(e.value("reason", "")) << "</td>";
    os << "</tr>\n";
    return os.str();
}

}  // namespace

void writeReportHtml(const std::filesystem::path& out_dir, const nlohmann::ordered_json& m) {
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>coopmap merge report</title>"
         "<style>body{font-family:sans-serif;margin:2em;max-width:1200px}"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;"
         "text-align:left}th{background:#eee}img{max-width:100%;border:1px solid #ccc}"
         ".pair{display:flex;gap:1em}.pair img{max-width:48%}</style></head><body>\n"
      << "<h1>coopmap merge report</h1>\n<p>Global frame: " << escape(m["global_frame"])
      << ". Mode: " << escape(m["mode"]) << ".</p>\n";
    h << "<h2>Robots</h2>\n<table><tr><th>robot</th><th>local "
         "map</th><th>T_global_robot</th></tr>\n";
    for (const auto& r : m["robots"])
        h << "<tr><td>" << r["index"].get<int>() << "</td><td>"
          << escape(r["localmap"].get<std::string>()) << "</td><td>"
          << (r["connected"].get<bool>() ? pose(r["T_global_robot"]) : "<b>not connected</b>")
          << "</td></tr>\n";
    h << "</table>\n";
    const std::string head =
        "<tr><th>robots</th><th>best pair (keyframes)</th><th>pairs used</th><th>final score "
        "[m&sup2;]</th><th>T_a_b</th><th>&sigma; x, y, yaw</th>";
    h << "<h2>Accepted robot pairs</h2>\n<table>" << head << "</tr>\n";
    for (const auto& e : m["edges"]) h << edgeRow(e, false);
    h << "</table>\n";
    if (!m["rejected"].empty()) {
        h << "<h2>Rejected robot pairs</h2>\n<table>" << head << "<th>reason</th></tr>\n";
        for (const auto& e : m["rejected"]) h << edgeRow(e, true);
        h << "</table>\n";
    }
    for (const auto& u : m["unconnected"])
        h << "<p><b>" << escape(u.get<std::string>()) << "</b></p>\n";
    if (m.contains("refinement")) {
        const auto& r = m["refinement"];
        h << "<h2>Joint refinement</h2>\n<p>";
        if (r.value("applied", false))
            h << "The merged robots' keyframe chains were solved with "
              << r["links_used"].get<int>() << " overlap links (" << r["links_dropped"].get<int>()
              << " dropped) and " << r["own_loops"].get<int>()
              << " own-map loops: the links' RMS disagreement went "
              << "from " << num(r["link_rms_before_m"], 3) << " m to "
              << num(r["link_rms_after_m"], 3) << " m; the largest change of a keyframe step was "
              << num(r["max_step_change_m"], 3) << " m and " << num(r["max_turn_change_deg"], 2)
              << "&deg;. The trajectories and the map are the refined ones; T_global_robot is the "
                 "rigid merge's.";
        else
            h << "Not applied: " << escape(r.value("note", std::string())) << ".";
        h << "</p>\n";
    }
    h << "<h2>Timing</h2>\n<table><tr><th>stage</th><th>seconds</th></tr>\n";
    for (const auto& [k, v] : m["timing_s"].items())
        h << "<tr><td>" << escape(k) << "</td><td>" << num(v) << "</td></tr>\n";
    h << "</table>\n<h2>Global map (top view)</h2>\n<img src=\"global_map.png\" alt=\"global "
         "map\">\n";
    for (const auto* list : {&m["edges"], &m["rejected"]})
        for (const auto& e : *list) {
            const auto dir = e["match"].get<std::string>();
            if (!std::filesystem::exists(out_dir / dir / "P_av.png")) continue;
            h << "<h3>Robots " << e["robots"][0].get<int>() << " and " << e["robots"][1].get<int>()
              << ": similarity (rows robot " << e["robots"][0].get<int>() << ", columns robot "
              << e["robots"][1].get<int>() << ")</h3>\n<div class=\"pair\"><img src=\"" << dir
              << "/P_av.png\" alt=\"P_av\"><img src=\"" << dir
              << "/P_dv.png\" alt=\"P_dv\"></div>\n";
        }
    h << "</body></html>\n";
    core::writeTextFileAtomically(out_dir / "report.html", h.str());
}

}  // namespace coopmap::apps
