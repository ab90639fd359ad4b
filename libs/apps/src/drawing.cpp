// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "drawing_impl.h"

namespace coopmap::apps {
using features::FeatureType;

namespace {
const char* const kTypeNames[6] = {"l_w", "a_w", "p_f", "p_F", "a_c", "r_c"};
const cv::Scalar kTypeColour[6] = {
    {200, 90, 20},   // l_w blue
    {30, 160, 30},   // a_w green
    {20, 110, 230},  // p_f orange
    {160, 30, 160},  // p_F purple
    {30, 30, 210},   // a_c red
    {150, 150, 0},   // r_c teal
};
const cv::Scalar kNoiseColour(170, 170, 170);

}  // namespace

cv::Mat drawKeyframeFeaturesBgr(const core::Keyframe& k,
                                const features::KeyframeFeatures& f,
                                const std::vector<features::Cluster>& clusters,
                                double window_half,
                                double canonical_size,
                                int side) {
    const int margin = 40, legend_w = 170;
    const double s = side / (2 * window_half);
    cv::Mat img(
        side + 2 * margin, side + 2 * margin + legend_w, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto px = [&](const Eigen::Vector2d& p) {
        return cv::Point(static_cast<int>(std::lround(margin + side / 2.0 + s * p.x())),
                         static_cast<int>(std::lround(margin + side / 2.0 - s * p.y())));
    };
    cv::rectangle(img,
                  px({-window_half, window_half}),
                  px({window_half, -window_half}),
                  cv::Scalar(220, 220, 220),
                  1);
    // The canonical 5 x 5 grid, drawn in the sensor frame.
    const mrpt::poses::CPose2D T_sensor_canon = -f.T_canon_sensor;
    const auto fromCanon = [&](double x, double y) {
        double sx = 0, sy = 0;
        T_sensor_canon.composePoint(x, y, sx, sy);
        return px({sx, sy});
    };
    for (int i = 0; i <= 5; ++i) {
        const double c = canonical_size * i / 5;
        cv::line(img,
                 fromCanon(c, 0),
                 fromCanon(c, canonical_size),
                 cv::Scalar(200, 230, 200),
                 1,
                 cv::LINE_AA);
        cv::line(img,
                 fromCanon(0, c),
                 fromCanon(canonical_size, c),
                 cv::Scalar(200, 230, 200),
                 1,
                 cv::LINE_AA);
    }
    // Each cluster point in the colour of the feature fitted to it (grey: noise); a cluster
    // can give several features (segmentation), each records its points.
    std::vector<std::vector<int>> type_of(clusters.size());
    for (std::size_t c = 0; c < clusters.size(); ++c)
        type_of[c].assign(clusters[c].points.size(), -1);
    for (const auto& ft : f.features) {
        if (ft.cluster < 0 || static_cast<std::size_t>(ft.cluster) >= clusters.size()) continue;
        const auto mark = [&](int c, const std::vector<int>& idx) {
            if (c < 0 || static_cast<std::size_t>(c) >= clusters.size()) return;
            auto& t = type_of[static_cast<std::size_t>(c)];
            for (const int i : idx)
                if (i >= 0 && static_cast<std::size_t>(i) < t.size())
                    t[static_cast<std::size_t>(i)] = static_cast<int>(ft.type);
        };
        mark(ft.cluster, ft.points);
        for (const auto& j : ft.joined) mark(j.cluster, j.points);
    }
    for (std::size_t c = 0; c < clusters.size(); ++c)
        for (std::size_t i = 0; i < clusters[c].points.size(); ++i) {
            const int t = type_of[c][i];
            cv::circle(img,
                       px(clusters[c].points[i]),
                       2,
                       t < 0 ? kNoiseColour : kTypeColour[t],
                       cv::FILLED,
                       cv::LINE_AA);
        }
    // Fitted geometry; the main line thick and black.
    for (std::size_t i = 0; i < f.features.size(); ++i) {
        const auto& ft = f.features[i];
        const auto& g = ft.sensor;
        const cv::Scalar col = kTypeColour[static_cast<int>(ft.type)];
        if (ft.type == FeatureType::a_w || ft.type == FeatureType::a_c) {
            if (g.vertices.empty()) continue;
            const Eigen::Vector2d d0 = g.vertices[0] - g.centre;
            const double a0 = std::atan2(d0.y(), d0.x());
            std::vector<cv::Point> arc;
            for (int q = 0; q <= 40; ++q) {
                const double a = a0 + g.span * q / 40;
                arc.push_back(px(g.centre + g.radius * Eigen::Vector2d(std::cos(a), std::sin(a))));
            }
            cv::polylines(img, arc, false, col, 2, cv::LINE_AA);
            cv::drawMarker(img, px(g.centre), col, cv::MARKER_CROSS, 8, 1);
        } else {
            std::vector<cv::Point> line;
            for (const auto& p : g.vertices) line.push_back(px(p));
            cv::polylines(img, line, false, col, 2, cv::LINE_AA);
            for (const auto& p : g.feet) cv::circle(img, px(p), 5, col, 2, cv::LINE_AA);
        }
        if (static_cast<int>(i) == f.main_feature && g.vertices.size() >= 2) {
            const auto seg = static_cast<std::size_t>(std::max(0, f.main_segment));
            if (seg + 1 < g.vertices.size())
                cv::line(img,
                         px(g.vertices[seg]),
                         px(g.vertices[seg + 1]),
                         cv::Scalar(0, 0, 0),
                         4,
                         cv::LINE_AA);
        }
    }
    cv::drawMarker(img, px({0, 0}), cv::Scalar(0, 0, 0), cv::MARKER_TRIANGLE_UP, 12, 2);
    const auto text = [&](const std::string& t, cv::Point p, double scale = 0.5) {
        cv::putText(
            img, t, p, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    };
    std::ostringstream title;
    title << "keyframe " << k.index << " (frame " << k.frame_index << ")  G = [";
    for (std::size_t t = 0; t < 6; ++t) title << (t ? " " : "") << f.G[t];
    title << "]  ground: " << features::toString(f.ground_status);
    text(title.str(), {margin, 25}, 0.55);
    // Legend.
    const int lx = side + 2 * margin;
    int ly = margin + 10;
    for (int t = 0; t < 6; ++t, ly += 24) {
        cv::rectangle(img, {lx, ly - 12}, {lx + 16, ly + 2}, kTypeColour[t], cv::FILLED);
        std::ostringstream os;
        os << kTypeNames[t] << ": " << f.G[static_cast<std::size_t>(t)];
        text(os.str(), {lx + 24, ly});
    }
    cv::rectangle(img, {lx, ly - 12}, {lx + 16, ly + 2}, kNoiseColour, cv::FILLED);
    {
        std::ostringstream os;
        os << "noise: " << f.noise_clusters;
        text(os.str(), {lx + 24, ly});
    }
    ly += 24;
    cv::line(img, {lx, ly - 5}, {lx + 16, ly - 5}, cv::Scalar(0, 0, 0), 4);
    text("main line", {lx + 24, ly});
    ly += 24;
    cv::line(img, {lx, ly - 5}, {lx + 16, ly - 5}, cv::Scalar(200, 230, 200), 2);
    text("canonical 5x5", {lx + 24, ly});
    ly += 24;
    {
        std::ostringstream os;
        os << "1 m = " << static_cast<int>(s) << " px";
        text(os.str(), {lx, ly});
    }
    return img;
}

cv::Vec3b heatmapColourBgr(float v, float lo, float hi) {
    if (std::isnan(v)) return {200, 200, 200};
    static const cv::Mat lut = [] {
        cv::Mat values(1, 256, CV_8UC1), out;
        for (int k = 0; k < 256; ++k) values.at<std::uint8_t>(0, k) = static_cast<std::uint8_t>(k);
        cv::applyColorMap(values, out, cv::COLORMAP_VIRIDIS);
        return out;
    }();
    const float u = hi > lo ? std::clamp((v - lo) / (hi - lo), 0.f, 1.f) : 0.f;
    return lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(u * 255)));
}

Rgb heatmapColour(float v, float lo, float hi) {
    const cv::Vec3b c = heatmapColourBgr(v, lo, hi);
    return {c[2], c[1], c[0]};
}

Rgb featureTypeColour(int type) {
    const cv::Scalar c = type >= 0 && type < 6 ? kTypeColour[type] : kNoiseColour;
    return {static_cast<std::uint8_t>(c[2]),
            static_cast<std::uint8_t>(c[1]),
            static_cast<std::uint8_t>(c[0])};
}

RgbImage drawKeyframeFeatures(const core::Keyframe& k,
                              const features::KeyframeFeatures& f,
                              const std::vector<features::Cluster>& clusters,
                              double window_half,
                              double canonical_size,
                              int side) {
    const cv::Mat bgr = drawKeyframeFeaturesBgr(k, f, clusters, window_half, canonical_size, side);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    RgbImage out;
    out.width = rgb.cols;
    out.height = rgb.rows;
    out.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
    return out;
}

}  // namespace coopmap::apps
