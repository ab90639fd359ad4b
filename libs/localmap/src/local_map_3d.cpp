// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/local_map_3d.h"

#include <Eigen/Geometry>

#include "coopmap/localmap/deskew.h"

namespace coopmap::localmap {
namespace {
constexpr double kStandstillTranslation = 0.05;  // [m] LiDAR poses this close: standing
constexpr double kImuKeep = 2.0;  // [s] IMU history kept behind the latest frame (bias window)
constexpr double kGravityWindow = 0.5;          // [s] standing IMU samples giving gravity
constexpr std::size_t kGravityMinSamples = 20;  // ... at least this many
constexpr double kStandingForce = 0.15;  // [m/s^2] samples' specific force this near their mean
constexpr double kStandingRate = 0.02;   // [rad/s] and the gyro under this: standing

Eigen::Vector3d translation(const mrpt::poses::CPose3D& T) { return {T.x(), T.y(), T.z()}; }

/// The velocity (sensor frame, m/s) of a constant twist from pose a to pose b over span seconds:
/// the chord in the rotation halfway between the two. Under a constant yaw rate the chord points
/// along the heading at half time; rotated by the end pose's rotation instead, it lags the turn
/// by half the span (a 5-frame window at 7.5 deg/s: 2 deg, a systematic sideways deskew error
/// that turned parking robot 1's first 90 deg bend 0.1-0.16 deg short, doc/localmap.md round 11).
Eigen::Vector3d twistVelocity(const mrpt::poses::CPose3D& Ta,
                              const mrpt::poses::CPose3D& Tb,
                              double span) {
    const Eigen::Quaterniond qa(Ta.getRotationMatrix().asEigen());
    const Eigen::Quaterniond qb(Tb.getRotationMatrix().asEigen());
    const Eigen::Quaterniond q_mid = qa.slerp(0.5, qb);
    return q_mid.conjugate() * (translation(Tb) - translation(Ta)) / span;
}

mrpt::poses::CPose3D withRotation(const mrpt::poses::CPose3D& T, const Eigen::Quaterniond& q) {
    mrpt::math::CMatrixDouble44 M;
    M.asEigen().setIdentity();
    M.asEigen().topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    M.asEigen().topRightCorner<3, 1>() = translation(T);
    return mrpt::poses::CPose3D(M);
}
}  // namespace

LocalMapBuilder3D::LocalMapBuilder3D(const OdometryParams& odometry, const MappingParams& mapping)
    : odometry_(odometry), mapping_(mapping), map_(mapping) {
    odometry_.validate();
    mapping_.validate();
}

void LocalMapBuilder3D::addImu(const core::ImuSample& s) {
    if (!imu_.empty() && s.timestamp <= imu_.back().timestamp) return;
    imu_.push_back(s);
}

const LidarOdometryStep& LocalMapBuilder3D::addFrame(const core::LidarFrame& frame) {
    while (imu_.size() > 2 && imu_[1].timestamp < frame.timestamp - kImuKeep) imu_.pop_front();
    imu_scratch_.assign(imu_.begin(), imu_.end());
    for (auto& s : imu_scratch_) s.gyro -= gyro_bias_;
    const bool have_imu = odometry_.use_imu && imu_scratch_.size() >= 2;
    Eigen::Matrix3d R_sensor_imu = Eigen::Matrix3d::Identity();
    if (have_imu)
        R_sensor_imu = ((-frame.T_robot_sensor) + imu_scratch_.back().T_robot_imu)
                           .getRotationMatrix()
                           .asEigen();

    // Prior: the IMU rotation since the previous frame and the previous translation.
    const double dt_frames = prev_ ? frame.timestamp - prev_time_ : 0.1;
    mrpt::poses::CPose3D prior = T_prev_cur_;
    if (prev_ && have_imu)
        prior = withRotation(
            T_prev_cur_, integrateGyro(imu_scratch_, R_sensor_imu, prev_time_, frame.timestamp));
    // ... and with imu_translation, the previous translation plus what the accelerometer says
    // changed (a robot pulling away: the constant-velocity prior lags it by a dt^2 a frame).
    if (prev_ && have_imu && odometry_.imu_translation && g_map_ && prev_prev_time_) {
        const Eigen::Vector3d t =
            imuTranslation(imu_scratch_,
                           R_sensor_imu,
                           *prev_prev_time_,
                           prev_time_,
                           frame.timestamp,
                           T_prev_cur_.getRotationMatrix().asEigen(),
                           translation(T_prev_cur_),
                           T_map_prev_.getRotationMatrix().asEigen().transpose() * *g_map_);
        prior.x(t.x());
        prior.y(t.y());
        prior.z(t.z());
    }

    // Deskew to the turn's start: first with the prior, then (below) again with the estimated
    // motion. Matching the prior-deskewed turn against a turn deskewed with its own estimate
    // damps velocity errors (factor -1/2 a frame); deskewing both with their priors oscillates.
    const double duration = frame.duration();
    const double sweep_share = dt_frames > 0 ? duration / dt_frames : 1.0;  // of a frame's motion
    // The translation within the turn: the velocity of the map poses over the last
    // deskew_velocity_window frames (anchored to the map, so a weak frame-to-frame estimate on
    // a featureless stretch does not feed back through the deskew), or the motion given.
    // The map poses do not change before the end of this frame: one velocity serves both
    // deskews and the motion check.
    const std::optional<MapMotion> recent = recentMapMotion();
    const auto sweepTranslation = [&](const mrpt::poses::CPose3D& T_motion) {
        if (!prev_ || !odometry_.deskew_translation) return Eigen::Vector3d::Zero().eval();
        if (odometry_.deskew_velocity_window > 0) {
            if (!recent) return Eigen::Vector3d::Zero().eval();
            return (duration * recent->velocity_sensor).eval();
        }
        return Eigen::Vector3d(sweep_share * translation(T_motion));
    };
    const auto sweepFor = [&](const mrpt::poses::CPose3D& T_motion) {
        if (!odometry_.deskew || duration <= 0) return SweepMotion();
        const Eigen::Vector3d t_sweep = sweepTranslation(T_motion);
        if (have_imu)
            return SweepMotion(imu_scratch_, R_sensor_imu, frame.timestamp, duration, t_sweep);
        const Eigen::Quaterniond q(T_motion.getRotationMatrix().asEigen());
        return SweepMotion(Eigen::Quaterniond::Identity().slerp(sweep_share, q), t_sweep, duration);
    };
    const auto deskewAll = [](const FrameFeatures& raw, const SweepMotion& sweep) {
        FrameFeatures f = raw;
        f.sharp_edges = deskew(raw.sharp_edges, sweep);
        f.edges = deskew(raw.edges, sweep);
        f.flat_ground = deskew(raw.flat_ground, sweep);
        f.planar = deskew(raw.planar, sweep);
        f.planar_ground = deskew(raw.planar_ground, sweep);
        return f;
    };
    const FrameFeatures raw = extractFeatures(frame, odometry_);
    // A partial turn (a capture's first or last): matched against full ones it pulls the pose
    // by tenths of a degree (the real einride capture's first turn, 60 % of a revolution).
    if (raw.azimuth_gap > odometry_.max_azimuth_gap) {
        ++partial_turns_;
        last_ = LidarOdometryStep{};
        last_.partial = true;
        last_.T_map_sensor = T_map_prev_;
        return last_;
    }
    SweepMotion sweep = sweepFor(T_prev_cur_);
    FrameFeatures f = deskewAll(raw, sweep);

    last_ = LidarOdometryStep{};
    mrpt::poses::CPose3D T_map_cur;
    bool suspicious = false;
    if (prev_) {
        last_.motion = estimateMotion(*prev_, f, prior, odometry_, have_imu);
        // A ground robot does not change its velocity by metres per second within a frame: such
        // a result is a weak match (a featureless view); the map decides at once.
        suspicious = (translation(last_.motion.T_prev_cur) - translation(prior)).norm() >
                     odometry_.max_motion_change;
        // The prior is the previous frame-to-frame result, which swings where the edges are few
        // (parking's channel): checked against it alone, a frame that swings back by less than
        // max_motion_change is kept off the map (a single-frame spike of up to 10 cm). So the
        // result is also checked against the map poses' recent velocity.
        if (odometry_.check_motion_against_map) {
            if (recent) {
                const Eigen::Vector3d t_ref = recent->velocity_sensor * dt_frames;
                suspicious = suspicious || (translation(last_.motion.T_prev_cur) - t_ref).norm() >
                                               odometry_.max_motion_change;
            }
        }
        T_map_cur = T_map_prev_ + last_.motion.T_prev_cur;
        if (odometry_.deskew) {
            sweep = sweepFor(last_.motion.T_prev_cur);
            f = deskewAll(raw, sweep);
        }
    }
    const bool refine =
        frames_ > 0 &&
        (suspicious || frames_ % static_cast<std::size_t>(mapping_.mapping_every) == 0);
    // The turn's floor (level_floor): for the refinement, and as the map's floor until it has one.
    const std::optional<FloorPlane> floor =
        mapping_.level_floor && (refine || !floor_map_)
            ? fitFloor(f.planar_ground, mapping_.level_floor_range)
            : std::nullopt;
    if (refine) {
        ++refinements_;
        const MapMatch m = map_.refine(f,
                                       T_map_cur,
                                       odometry_,
                                       floor ? &*floor : nullptr,
                                       floor_map_ ? &*floor_map_ : nullptr,
                                       have_imu);
        if (m.floor_used)
            ++floor_used_;
        else if (mapping_.level_floor)
            ++floor_skipped_;
        if (m.ok) {
            T_map_cur = m.T_map_sensor;
            last_.mapped = true;
        } else {
            ++prior_only_;
        }
    }
    if (floor && !floor_map_) floor_map_ = toMap(*floor, T_map_cur);
    if (frames_ == 0 || last_.mapped) {
        const bool far =
            !last_insert_ || (T_map_cur - *last_insert_).norm() > mapping_.map_insert_distance ||
            Eigen::AngleAxisd((T_map_cur - *last_insert_).getRotationMatrix().asEigen()).angle() >
                mapping_.map_insert_rotation;
        if (far) {
            map_.insert(f, T_map_cur);
            last_insert_ = T_map_cur;
        }
    }
    // The next prior is the frame-to-frame motion, not the map-refined one: a refinement corrects
    // the drift of several frames, and taken as velocity it overshoots (LOAM keeps odometry and
    // mapping apart the same way).
    if (prev_) {
        T_prev_cur_ = last_.motion.T_prev_cur;
        blind_since_refined_ = blind_since_refined_ || last_.motion.horizontal_from_prior;
    }
    // ... except where the frames could not measure it (prior_from_map): a frame whose edges
    // are too few keeps the prior's t_x, t_y and yaw, so along a plain corridor the odometry
    // repeats the speed it had, and a robot that stops keeps it (the simulated lab's robot 2,
    // stopped in a corridor with 6-9 edge matches a frame: 8.5 cm a frame between refinements,
    // a 17 cm sawtooth in its last poses). After a refinement, such a stretch takes the
    // horizontal velocity of the map poses since the previous refined frame (the displacement
    // of one refined frame would overshoot: it holds the drift of several frames).
    if (last_.mapped && odometry_.prior_from_map && blind_since_refined_ && last_refined_) {
        const auto& [t_ref, T_ref] = *last_refined_;
        const double span = frame.timestamp - t_ref;
        if (span > 0 && dt_frames > 0) {
            const Eigen::Vector3d v = twistVelocity(T_ref, T_map_cur, span) * dt_frames;
            T_prev_cur_.x(v.x());
            T_prev_cur_.y(v.y());
        }
    }
    if (last_.mapped || frames_ == 0) {
        last_refined_.emplace(frame.timestamp, T_map_cur);
        blind_since_refined_ = false;
    }
    last_.T_map_sensor = T_map_cur;
    trajectory_.push_back(frame.timestamp, T_map_cur);
    if (frames_ % static_cast<std::size_t>(mapping_.keyframe_every) == 0) {
        core::Keyframe k;
        k.index = static_cast<int>(keyframes_.size());
        k.frame_index = static_cast<int>(frames_);
        k.timestamp = frame.timestamp;
        k.T_map_sensor = T_map_cur;
        k.data = deskew(frame, sweep);
        keyframes_.push_back(std::move(k));
    }
    if (have_imu && odometry_.gyro_bias_window > 0)
        updateGyroBias(frame.timestamp, T_map_cur, R_sensor_imu);
    map_poses_.emplace_back(frame.timestamp, T_map_cur);
    while (map_poses_.size() > static_cast<std::size_t>(odometry_.deskew_velocity_window) + 1)
        map_poses_.pop_front();
    if (have_imu && odometry_.imu_translation && !g_map_)
        g_map_ = standingGravity(T_map_cur, R_sensor_imu);
    prev_ = std::move(f);
    if (frames_ > 0) prev_prev_time_ = prev_time_;
    prev_time_ = frame.timestamp;
    T_map_prev_ = T_map_cur;
    ++frames_;
    return last_;
}

std::optional<LocalMapBuilder3D::MapMotion> LocalMapBuilder3D::recentMapMotion() const {
    if (map_poses_.size() < 2) return std::nullopt;
    const auto& [ta, Ta] = map_poses_.front();
    const auto& [tb, Tb] = map_poses_.back();
    if (tb - ta <= 0) return std::nullopt;
    return MapMotion{twistVelocity(Ta, Tb, tb - ta), tb - ta};
}

std::optional<Eigen::Vector3d> LocalMapBuilder3D::standingGravity(
    const mrpt::poses::CPose3D& T_map_cur, const Eigen::Matrix3d& R_sensor_imu) const {
    // The mean specific force of the IMU samples of the last kGravityWindow while the robot stands
    // (recordings usually start so) is minus gravity; standing: every sample's force within
    // kStandingForce of the mean, and the gyro still.
    const double t_end = imu_scratch_.back().timestamp;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const auto& s : imu_scratch_)
        if (s.timestamp >= t_end - kGravityWindow) {
            mean += s.accel;
            ++n;
        }
    if (n < kGravityMinSamples) return std::nullopt;
    mean /= static_cast<double>(n);
    for (const auto& s : imu_scratch_)
        if (s.timestamp >= t_end - kGravityWindow &&
            ((s.accel - mean).norm() > kStandingForce || s.gyro.norm() > kStandingRate))
            return std::nullopt;
    return (-(T_map_cur.getRotationMatrix().asEigen() * R_sensor_imu * mean)).eval();
}

void LocalMapBuilder3D::updateGyroBias(double t,
                                       const mrpt::poses::CPose3D& T_map_cur,
                                       const Eigen::Matrix3d& R_sensor_imu) {
    // Gyro bias while the robot stands (recordings usually start so): over the last
    // gyro_bias_window frames the LiDAR poses have not moved, so the bias-corrected gyro rotation
    // is the remaining bias; a running mean of it. Not while moving: there the difference holds
    // the LiDAR's own drift too, which the gyro would then learn.
    recent_.emplace_back(t, T_map_cur);
    const auto window = static_cast<std::size_t>(odometry_.gyro_bias_window);
    while (recent_.size() > window + 1) recent_.pop_front();
    if (recent_.size() <= window) return;
    const auto& [ta, Ta] = recent_.front();
    for (const auto& [tk, Tk] : recent_)
        if ((Tk - Ta).norm() > kStandstillTranslation) return;
    if (t - ta <= 0 || imu_scratch_.front().timestamp > ta) return;
    const Eigen::Matrix3d R_lidar = (recent_.back().second - Ta).getRotationMatrix().asEigen();
    const Eigen::Matrix3d R_imu =
        integrateGyro(imu_scratch_, R_sensor_imu, ta, t).toRotationMatrix();
    const Eigen::AngleAxisd e(R_lidar.transpose() * R_imu);  // sensor frame, remaining bias * dt
    const Eigen::Vector3d rate = R_sensor_imu.transpose() * (e.angle() * e.axis()) / (t - ta);
    ++bias_updates_;
    gyro_bias_ += rate / static_cast<double>(bias_updates_);
}

}  // namespace coopmap::localmap
