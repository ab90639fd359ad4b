// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/imu.h"

#include <mrpt/system/datetime.h>

#include <cmath>

namespace coopmap::sim {
namespace {
Eigen::Isometry3d toIso(const mrpt::poses::CPose3D& p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = p.getRotationMatrix().asEigen();
    T.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
    return T;
}
}  // namespace

ImuTruth imuTruth(const RobotMotion& m, const Eigen::Isometry3d& T_robot_imu, double t) {
    constexpr double hr = 2.5e-3, hp = 5e-3;  // [s] differentiation steps (planner runs at 1 kHz)
    const auto pose = [&](double tt) { return m.isoWorldRobot(tt) * T_robot_imu; };
    const Eigen::Isometry3d T0 = pose(t);
    const Eigen::Matrix3d dR = pose(t - hr).linear().transpose() * pose(t + hr).linear();
    const Eigen::AngleAxisd aa(dR);
    ImuTruth out;
    out.gyro = aa.axis() * aa.angle() / (2 * hr);
    const Eigen::Vector3d a_world =
        (pose(t + hp).translation() - 2 * T0.translation() + pose(t - hp).translation()) /
        (hp * hp);
    out.accel = T0.linear().transpose() * (a_world + Eigen::Vector3d(0, 0, kGravity));
    return out;
}

std::vector<core::ImuSample> simulateImu(const RobotMotion& m,
                                         const mrpt::poses::CPose3D& T_robot_imu,
                                         const ImuModelParams& params,
                                         double t0,
                                         std::mt19937_64& rng) {
    params.validate();
    const Eigen::Isometry3d T_ri = toIso(T_robot_imu);
    std::normal_distribution<double> n01(0, 1);
    // Drawn one by one: the order of evaluation of constructor arguments is unspecified.
    const auto randVec = [&](double sigma) -> Eigen::Vector3d {
        const double a = n01(rng);
        const double b = n01(rng);
        const double c = n01(rng);
        return {a * sigma, b * sigma, c * sigma};
    };
    Eigen::Vector3d bg = randVec(params.gyro_bias_init), ba = randVec(params.accel_bias_init);
    const double dt = 1.0 / params.rate;
    const auto n = static_cast<std::size_t>(std::floor(m.duration() * params.rate + 1e-9));
    std::vector<core::ImuSample> out;
    out.reserve(n + 1);
    for (std::size_t k = 0; k <= n; ++k) {
        const double t = static_cast<double>(k) * dt;
        const ImuTruth truth = imuTruth(m, T_ri, t);
        core::ImuSample s;
        s.timestamp = t0 + t;
        s.gyro = truth.gyro + bg + randVec(params.gyro_noise);
        s.accel = truth.accel + ba + randVec(params.accel_noise);
        s.T_robot_imu = T_robot_imu;
        out.push_back(s);
        bg += randVec(params.gyro_bias_walk * std::sqrt(dt));
        ba += randVec(params.accel_bias_walk * std::sqrt(dt));
    }
    return out;
}

mrpt::obs::CObservationIMU::Ptr toObservation(const core::ImuSample& s, const std::string& label) {
    using namespace mrpt::obs;
    auto obs = CObservationIMU::Create();
    obs->sensorLabel = label;
    obs->timestamp = mrpt::Clock::fromDouble(s.timestamp);
    obs->sensorPose = s.T_robot_imu;
    obs->set(IMU_X_ACC, s.accel.x());
    obs->set(IMU_Y_ACC, s.accel.y());
    obs->set(IMU_Z_ACC, s.accel.z());
    obs->set(IMU_WX, s.gyro.x());
    obs->set(IMU_WY, s.gyro.y());
    obs->set(IMU_WZ, s.gyro.z());
    return obs;
}

}  // namespace coopmap::sim
