// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/ply.h"

#include <coopmap/core/atomic_file.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace coopmap::io {

void savePly(const std::filesystem::path& path, const std::vector<ColoredPoint>& points) {
    std::ostringstream os(std::ios::binary);
    os << "ply\nformat binary_little_endian 1.0\ncomment coopmap\nelement vertex " << points.size()
       << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
          "property uchar green\nproperty uchar blue\nend_header\n";
    for (const auto& q : points) {
        os.write(reinterpret_cast<const char*>(q.p.data()), 3 * sizeof(float));
        os.write(reinterpret_cast<const char*>(q.rgb.data()), 3);
    }
    core::writeTextFileAtomically(path, os.str());
}

std::vector<ColoredPoint> loadPly(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error(path.string() + ": cannot open PLY file");
    std::string line;
    std::size_t n = 0;
    int props = 0;
    bool binary = false, has_rgb = false;
    while (std::getline(f, line)) {
        if (line.rfind("format binary_little_endian", 0) == 0) binary = true;
        if (line.rfind("element vertex ", 0) == 0) n = std::stoul(line.substr(15));
        if (line.rfind("property float", 0) == 0) ++props;
        if (line.rfind("property uchar red", 0) == 0) has_rgb = true;
        if (line == "end_header") break;
    }
    if (!binary || props != 3) throw std::runtime_error(path.string() + ": not a coopmap PLY file");
    std::vector<ColoredPoint> out(n);
    for (auto& q : out) {
        f.read(reinterpret_cast<char*>(q.p.data()), 3 * sizeof(float));
        if (has_rgb) f.read(reinterpret_cast<char*>(q.rgb.data()), 3);
    }
    if (!f) throw std::runtime_error(path.string() + ": truncated PLY file");
    return out;
}

std::vector<ColoredPoint> voxelDownsample(const std::vector<ColoredPoint>& points, double voxel) {
    if (voxel <= 0) throw std::invalid_argument("voxelDownsample: voxel must be > 0");
    struct Acc {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        std::array<std::uint8_t, 3> rgb{};
        int n = 0;
    };
    const auto cell = [voxel](float v) {
        return static_cast<std::int64_t>(std::floor(static_cast<double>(v) / voxel)) & 0x1FFFFF;
    };
    std::unordered_map<std::uint64_t, std::size_t> index;
    std::vector<Acc> acc;
    for (const auto& q : points) {
        const std::uint64_t key = (static_cast<std::uint64_t>(cell(q.p.x())) << 42) |
                                  (static_cast<std::uint64_t>(cell(q.p.y())) << 21) |
                                  static_cast<std::uint64_t>(cell(q.p.z()));
        auto [it, inserted] = index.try_emplace(key, acc.size());
        if (inserted) acc.push_back({Eigen::Vector3d::Zero(), q.rgb, 0});
        auto& a = acc[it->second];
        a.sum += q.p.cast<double>();
        ++a.n;
    }
    std::vector<ColoredPoint> out;
    out.reserve(acc.size());
    for (const auto& a : acc) out.push_back({(a.sum / a.n).cast<float>(), a.rgb});
    return out;
}

}  // namespace coopmap::io
