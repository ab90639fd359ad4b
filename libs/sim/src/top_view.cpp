// SPDX-License-Identifier: BSD-3-Clause
// Top-view PNG of a scene with the robots' paths (OpenCV).
#include <coopmap/core/atomic_file.h>
#include <coopmap/sim/geometry.h>
#include <coopmap/sim/simulate.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace coopmap::sim {

void writeTopView(const Scene& scene,
                  const std::vector<core::Trajectory>& paths,
                  const std::vector<std::string>& names,
                  const std::filesystem::path& png) {
    const SceneGeometry g(scene);
    Eigen::Vector4d b = g.bounds();  // includes a 1 m grid margin
    for (const auto& p : paths)
        for (const auto& s : p) {
            b[0] = std::min(b[0], s.pose.x() - 1);
            b[1] = std::min(b[1], s.pose.y() - 1);
            b[2] = std::max(b[2], s.pose.x() + 1);
            b[3] = std::max(b[3], s.pose.y() + 1);
        }
    const double w = b[2] - b[0], h = b[3] - b[1];
    const double ppm = std::min(40.0, 1600.0 / std::max(w, h));  // pixels per metre
    const int W = static_cast<int>(std::ceil(w * ppm)),
              H = static_cast<int>(std::ceil(h * ppm)) + 40;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto px = [&](const Eigen::Vector2d& p) {
        return cv::Point(static_cast<int>(std::lround((p.x() - b[0]) * ppm)),
                         static_cast<int>(std::lround((b[3] - p.y()) * ppm)));
    };
    const int thick = std::max(2, static_cast<int>(ppm / 12));
    for (const auto& p : g.primitives()) {
        const auto type = g.structures()[p.structure].type;
        const cv::Scalar colour = type == StructureType::Beam      ? cv::Scalar(230, 200, 160)
                                  : type == StructureType::Clutter ? cv::Scalar(0, 150, 255)
                                                                   : cv::Scalar(40, 40, 40);
        switch (p.kind) {
            case Primitive::Kind::Segment:
                cv::line(img,
                         px(p.a),
                         px(p.b),
                         p.part < 0 ? cv::Scalar(170, 170, 170) : colour,
                         thick,
                         cv::LINE_AA);
                break;
            case Primitive::Kind::Arc: {
                std::vector<cv::Point> pts;
                for (int i = 0; i <= 64; ++i) {
                    const double a = p.angle_from + p.angle_span * i / 64.0;
                    pts.push_back(px(p.a + p.radius * Eigen::Vector2d(std::cos(a), std::sin(a))));
                }
                cv::polylines(img, pts, false, colour, thick, cv::LINE_AA);
                break;
            }
            case Primitive::Kind::Cylinder:
                cv::circle(img,
                           px(p.a),
                           std::max(2, static_cast<int>(p.radius * ppm)),
                           colour,
                           cv::FILLED,
                           cv::LINE_AA);
                break;
            case Primitive::Kind::Box: {
                std::vector<cv::Point> pts;
                for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
                    const Eigen::Vector2d l(sx * p.b.x(), sy * p.b.y());
                    pts.push_back(px(p.a + Eigen::Vector2d(p.cos_yaw * l.x() - p.sin_yaw * l.y(),
                                                           p.sin_yaw * l.x() + p.cos_yaw * l.y())));
                }
                if (type == StructureType::Beam) {
                    cv::polylines(img, pts, true, colour, 1, cv::LINE_AA);
                } else {
                    cv::fillConvexPoly(img, pts, colour, cv::LINE_AA);
                }
                break;
            }
        }
    }
    const cv::Scalar colours[] = {
        {40, 40, 220}, {200, 90, 20}, {40, 160, 40}, {180, 40, 180}, {0, 140, 200}};
    for (std::size_t k = 0; k < paths.size(); ++k) {
        const cv::Scalar c = colours[k % 5];
        std::vector<cv::Point> pts;
        for (const auto& s : paths[k]) pts.push_back(px({s.pose.x(), s.pose.y()}));
        if (pts.empty()) continue;
        cv::polylines(img, pts, false, c, 2, cv::LINE_AA);
        cv::circle(img, pts.front(), 7, c, cv::FILLED, cv::LINE_AA);
        cv::rectangle(
            img, pts.back() - cv::Point(6, 6), pts.back() + cv::Point(6, 6), c, cv::FILLED);
        const std::string label = k < names.size() ? names[k] : "robot " + std::to_string(k + 1);
        cv::putText(img,
                    label,
                    pts.front() + cv::Point(9, -9),
                    cv::FONT_HERSHEY_SIMPLEX,
                    0.6,
                    c,
                    2,
                    cv::LINE_AA);
    }
    // Caption and a 5 m scale bar along the bottom.
    const int y = H - 15;
    cv::line(img, {10, y}, {10 + static_cast<int>(5 * ppm), y}, cv::Scalar(0, 0, 0), 3);
    cv::putText(img,
                "5 m",
                {15 + static_cast<int>(5 * ppm), y + 5},
                cv::FONT_HERSHEY_SIMPLEX,
                0.5,
                {0, 0, 0},
                1,
                cv::LINE_AA);
    cv::putText(img,
                "scene '" + scene.name +
                    "': walls, columns (dark), beams (blue outline), clutter (orange); "
                    "paths: start dot, end square",
                {30 + static_cast<int>(5 * ppm) + 40, y + 5},
                cv::FONT_HERSHEY_SIMPLEX,
                0.45,
                {60, 60, 60},
                1,
                cv::LINE_AA);
    std::vector<uchar> buf;
    if (!cv::imencode(".png", img, buf)) throw std::runtime_error("cannot encode " + png.string());
    core::writeTextFileAtomically(
        png, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace coopmap::sim
