// SPDX-License-Identifier: BSD-3-Clause
#include "png.h"

#include <coopmap/core/atomic_file.h>

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace coopmap::apps {

void savePng(const std::filesystem::path& png, const cv::Mat& img) {
    std::vector<uchar> buf;
    if (!cv::imencode(".png", img, buf))
        throw std::runtime_error(png.string() + ": cannot encode PNG");
    core::writeTextFileAtomically(
        png, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace coopmap::apps
