// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/core/trajectory.h"

#include <mrpt/poses/CPose3DQuat.h>
#include <mrpt/poses/Lie/SE.h>

#include <algorithm>
#include <stdexcept>

namespace coopmap::core {

Trajectory::Trajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
    std::stable_sort(
        poses_.begin(), poses_.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
}

void Trajectory::push_back(double t, const mrpt::poses::CPose3D& pose) {
    if (!poses_.empty() && t < poses_.back().t)
        throw std::invalid_argument("Trajectory::push_back: time goes backwards");
    poses_.push_back({t, pose});
}

std::optional<mrpt::poses::CPose3D> Trajectory::interpolate(double t, double max_gap) const {
    if (poses_.empty() || t < poses_.front().t || t > poses_.back().t) return std::nullopt;
    auto it = std::lower_bound(
        poses_.begin(), poses_.end(), t, [](const auto& p, double tt) { return p.t < tt; });
    if (it->t == t) return it->pose;
    const auto& b = *it;
    const auto& a = *(it - 1);
    if (b.t - a.t > max_gap) return std::nullopt;
    const double u = (t - a.t) / (b.t - a.t);
    // Interpolate on SE(3) via the relative motion: T = A * exp(u * log(A^-1 B)).
    using SE3 = mrpt::poses::Lie::SE<3>;
    const mrpt::poses::CPose3D rel = b.pose - a.pose;
    const auto xi = SE3::log(rel);
    mrpt::math::CVectorFixedDouble<6> step;
    for (int k = 0; k < 6; ++k) step[k] = u * xi[k];
    return a.pose + SE3::exp(step);
}

double Trajectory::pathLength() const {
    double len = 0;
    for (std::size_t i = 1; i < poses_.size(); ++i)
        len += poses_[i].pose.translation().distanceTo(poses_[i - 1].pose.translation());
    return len;
}

Trajectory Trajectory::transformed(const mrpt::poses::CPose3D& T_new_old) const {
    Trajectory out;
    out.poses_.reserve(poses_.size());
    for (const auto& p : poses_) out.poses_.push_back({p.t, T_new_old + p.pose});
    return out;
}

}  // namespace coopmap::core
