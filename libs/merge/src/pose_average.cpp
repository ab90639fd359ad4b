// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/pose_average.h"

#include <mrpt/poses/CPose3DQuat.h>

#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace coopmap::merge {
using mrpt::poses::CPose3D;

CPose3D weightedMean(std::span<const CPose3D> poses, std::span<const double> weights) {
    if (poses.empty() || poses.size() != weights.size())
        throw std::invalid_argument("weightedMean: need as many weights as poses, at least one");
    double sum = 0;
    for (double w : weights) {
        if (!(w >= 0)) throw std::invalid_argument("weightedMean: weights must be >= 0");
        sum += w;
    }
    if (!(sum > 0)) throw std::invalid_argument("weightedMean: the weights sum to zero");
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    for (std::size_t i = 0; i < poses.size(); ++i) {
        const double w = weights[i] / sum;
        t += w * Eigen::Vector3d(poses[i].x(), poses[i].y(), poses[i].z());
        const mrpt::poses::CPose3DQuat q(poses[i]);
        const Eigen::Vector4d v(q.quat().r(), q.quat().x(), q.quat().y(), q.quat().z());
        M += w * v * v.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
    Eigen::Vector4d q = es.eigenvectors().col(3);  // largest eigenvalue
    if (q(0) < 0) q = -q;
    mrpt::math::CQuaternionDouble quat(q(0), q(1), q(2), q(3));
    quat.normalize();
    return CPose3D(mrpt::poses::CPose3DQuat(t.x(), t.y(), t.z(), quat));
}

std::vector<double> inverseScoreWeights(std::span<const double> scores, double min_score) {
    std::vector<double> w;
    w.reserve(scores.size());
    for (double s : scores) w.push_back(1.0 / std::max(s, min_score));
    return w;
}

}  // namespace coopmap::merge
