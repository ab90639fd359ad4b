// SPDX-License-Identifier: BSD-3-Clause
// Velodyne VLP-16 model: 16 lasers at -15..+15 deg every 2 deg, fired one after the other
// (2.304 us apart) in firing sequences spread over a turn (1800 columns at 10 Hz, 0.2 deg), each
// return cast from the sensor pose at its own time (so a turn is distorted by the motion).
#pragma once

#include <coopmap/core/lidar_frame.h>
#include <coopmap/sim/geometry.h>
#include <coopmap/sim/motion.h>
#include <coopmap/sim/params.h>
#include <mrpt/obs/CObservationPointCloud.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace coopmap::sim {

/// VLP-16 constants (data sheet).
struct Vlp16 {
    static constexpr int kLasers = 16;
    static constexpr double kLaserInterval = 2.304e-6;  ///< [s] between two lasers of a sequence
    /// [rad] elevation of laser `id` (firing order: -15, 1, -13, 3, ... , -1, 15 deg).
    static double elevation(int id) { return ((id % 2) ? id : id - 15) * M_PI / 180.0; }
    /// Ring (0 = lowest beam) of laser `id`.
    static int ring(int id) { return ((id % 2) ? id + 15 : id) / 2; }
    /// Columns (firing sequences) per turn: 0.2 deg azimuth steps at 10 Hz, 0.1 deg at 5 Hz.
    static int columns(double rotation_rate) {
        return static_cast<int>(std::lround(18000.0 / rotation_rate));
    }
};

/// One simulated return, with what it hit (the truth).
struct LidarReturn {
    std::uint16_t column = 0;        ///< firing sequence within the turn
    std::uint8_t laser = 0;          ///< laser id in firing order
    float range = 0;                 ///< [m] measured (noise added)
    float intensity = 0;             ///< 0..255
    float time = 0;                  ///< [s] since the turn's first firing
    int primitive = -1;              ///< SceneGeometry primitive (kFloorHit, kCeilingHit)
    std::int8_t face = -1;           ///< box face hit (RayHit::face), -1 otherwise
    Eigen::Vector3f point{0, 0, 0};  ///< [m] measured point in the sensor frame at firing time
    Eigen::Vector3f world{0, 0, 0};  ///< [m] true hit point in the world
};

/// One turn of the sensor.
struct LidarTurn {
    double timestamp = 0;  ///< [s] UNIX time of the first firing
    int columns = 1800;
    std::vector<LidarReturn> returns;  ///< ordered by column, then laser
};

/// Casts the turns of a VLP-16 mounted at `T_robot_sensor` on a moving robot.
class Vlp16Simulator {
public:
    Vlp16Simulator(const SceneGeometry& geometry, const LidarModelParams& params);

    /// The turn whose first firing is at robot time `t` (seconds since the robot's start);
    /// `t0` is the UNIX time of the robot's start. `rng` draws noise and dropouts.
    [[nodiscard]] LidarTurn simulateTurn(const RobotMotion& motion,
                                         const Eigen::Isometry3d& T_robot_sensor,
                                         double t,
                                         double t0,
                                         std::mt19937_64& rng) const;
    [[nodiscard]] const LidarModelParams& params() const { return params_; }
    [[nodiscard]] int columns() const { return columns_; }

private:
    const SceneGeometry& geometry_;
    LidarModelParams params_;
    int columns_ = 1800;
    double column_period_ = 0;
    std::vector<Eigen::Vector3d>
        dirs_;  ///< [column * 16 + laser] unit direction in the sensor frame
    std::array<Eigen::Vector3d, Vlp16::kLasers> origins_{};  ///< [laser] in the sensor frame
};

/// The turn as a core::LidarFrame (points in the sensor frame, per-point time and ring).
[[nodiscard]] core::LidarFrame toLidarFrame(const LidarTurn& turn,
                                            const std::string& label,
                                            const mrpt::poses::CPose3D& T_robot_sensor);
/// The turn as MRPT's CObservationPointCloud (CPointsMapXYZI, in the sensor frame). MRPT 2.5.8 has
/// no points map with per-point time or ring: ring follows from the elevation, time from the
/// azimuth (the head turns clockwise from +x at a constant rate).
[[nodiscard]] mrpt::obs::CObservationPointCloud::Ptr toPointCloudObservation(
    const LidarTurn& turn, const std::string& label, const mrpt::poses::CPose3D& T_robot_sensor);

}  // namespace coopmap::sim
