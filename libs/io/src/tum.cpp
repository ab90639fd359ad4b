// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/tum.h"

#include <coopmap/core/atomic_file.h>
#include <mrpt/poses/CPose3DQuat.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace coopmap::io {

core::Trajectory loadTum(const std::filesystem::path& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error(path.string() + ": cannot open TUM trajectory");
    std::vector<core::StampedPose> poses;
    std::string line;
    int line_no = 0;
    while (std::getline(f, line)) {
        ++line_no;
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        std::istringstream is(line);
        double t, x, y, z, qx, qy, qz, qw;
        if (!(is >> t >> x >> y >> z >> qx >> qy >> qz >> qw))
            throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                                     ": expected 't x y z qx qy qz qw'");
        const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
        if (!(n > 0.5 && n < 1.5))
            throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                                     ": quaternion is not unit length");
        mrpt::math::CQuaternionDouble q(qw / n, qx / n, qy / n, qz / n);
        poses.push_back({t, mrpt::poses::CPose3D(mrpt::poses::CPose3DQuat(x, y, z, q))});
    }
    return core::Trajectory(std::move(poses));
}

void saveTum(const std::filesystem::path& path, const core::Trajectory& trajectory) {
    std::ostringstream os;
    os.precision(17);
    os << "# t x y z qx qy qz qw\n";
    for (const auto& p : trajectory) {
        const mrpt::poses::CPose3DQuat q(p.pose);
        double s = q.quat().r() < 0 ? -1.0 : 1.0;
        os << p.t << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << s * q.quat().x() << ' '
           << s * q.quat().y() << ' ' << s * q.quat().z() << ' ' << s * q.quat().r() << '\n';
    }
    core::writeTextFileAtomically(path, os.str());
}

}  // namespace coopmap::io
