// SPDX-License-Identifier: BSD-3-Clause
// Writing OpenCV images as PNG, atomically.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace coopmap::apps {

/// Encodes `img` as PNG and writes it atomically. Throws std::runtime_error naming the file.
void savePng(const std::filesystem::path& png, const cv::Mat& img);

}  // namespace coopmap::apps
