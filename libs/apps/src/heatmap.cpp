// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/core/atomic_file.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "coopmap/apps/match_job.h"
#include "drawing_impl.h"

namespace coopmap::apps {

void saveHeatmap(const std::filesystem::path& png,
                 const Eigen::MatrixXf& m,
                 float lo,
                 float hi,
                 const std::string& title,
                 std::optional<std::pair<int, int>> mark) {
    const int rows = static_cast<int>(m.rows()), cols = static_cast<int>(m.cols());
    // Cells of at least 2 px, the matrix at most ~900 px on its long side.
    const int cell = std::clamp(900 / std::max({rows, cols, 1}), 1, 24);
    const int W = cols * cell, H = rows * cell;
    const int left = 70, top = 40, bar_w = 20, right = 90, bottom = 50;
    cv::Mat img(H + top + bottom, W + left + right, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto colour = [&](float v) { return heatmapColourBgr(v, lo, hi); };
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            cv::rectangle(img,
                          cv::Rect(left + c * cell, top + r * cell, cell, cell),
                          cv::Scalar(colour(m(r, c))),
                          cv::FILLED);
    if (mark) {
        const cv::Point centre(left + mark->second * cell + cell / 2,
                               top + mark->first * cell + cell / 2);
        cv::circle(img, centre, std::max(6, cell), cv::Scalar(0, 0, 255), 2);
    }
    // Colour bar with its range.
    const int bx = left + W + 20;
    for (int y = 0; y < H; ++y) {
        const float v =
            hi - (hi - lo) * static_cast<float>(y) / static_cast<float>(std::max(1, H - 1));
        cv::line(img, {bx, top + y}, {bx + bar_w, top + y}, cv::Scalar(colour(v)));
    }
    const auto text = [&](const std::string& s, cv::Point p, double scale = 0.45) {
        cv::putText(
            img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    };
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", static_cast<double>(hi));
    text(buf, {bx + bar_w + 4, top + 10});
    std::snprintf(buf, sizeof buf, "%.2f", static_cast<double>(lo));
    text(buf, {bx + bar_w + 4, top + H});
    text(title, {left, 25}, 0.6);
    text("robot B keyframe -> (" + std::to_string(cols) + ")", {left, top + H + 30});
    text("A (" + std::to_string(rows) + ")", {5, top + 15});
    text("|", {25, top + 35});
    text("v", {22, top + 50});
    core::writeFileAtomically(png, [&](const std::filesystem::path& tmp) {
        if (!cv::imwrite(tmp.string() + ".png", img))
            throw std::runtime_error(png.string() + ": cannot write PNG");
        std::filesystem::rename(tmp.string() + ".png", tmp);
    });
}

}  // namespace coopmap::apps
