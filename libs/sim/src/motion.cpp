// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/motion.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace coopmap::sim {
namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// The route as a polyline with cumulative distances.
struct Path {
    std::vector<Eigen::Vector2d> p;
    std::vector<double> s;  ///< cumulative distance at each point
    [[nodiscard]] double length() const { return s.back(); }
    [[nodiscard]] Eigen::Vector2d at(double d) const {
        d = std::clamp(d, 0.0, length());
        const auto it = std::upper_bound(s.begin(), s.end(), d);
        const std::size_t i =
            std::min<std::size_t>(static_cast<std::size_t>(it - s.begin()), p.size() - 1);
        if (i == 0) return p.front();
        const double len = s[i] - s[i - 1];
        return p[i - 1] + (p[i] - p[i - 1]) * ((d - s[i - 1]) / len);
    }
    /// Distance along the path of the closest point to q on segments [i0, i1).
    [[nodiscard]] double project(const Eigen::Vector2d& q, std::size_t i0, std::size_t i1) const {
        double best = 1e18, best_s = s[i0];
        for (std::size_t i = i0; i < std::min(i1, p.size() - 1); ++i) {
            const Eigen::Vector2d e = p[i + 1] - p[i];
            const double u = std::clamp((q - p[i]).dot(e) / e.squaredNorm(), 0.0, 1.0);
            const double d = (p[i] + u * e - q).squaredNorm();
            if (d < best) {
                best = d;
                best_s = s[i] + u * (s[i + 1] - s[i]);
            }
        }
        return best_s;
    }
};
}  // namespace

RobotMotion::RobotMotion(const RobotRoute& route,
                         const MotionParams& params,
                         double floor_z,
                         std::uint64_t seed)
    : name_(route.name), params_(params), floor_z_(floor_z) {
    params.validate();
    if (route.waypoints.size() < 2)
        throw std::runtime_error(route.name + ": a route needs two waypoints");
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uphase(0, 2 * M_PI);
    for (double& ph : phase_) ph = uphase(rng);

    Path path;
    path.p = route.waypoints;
    path.s = {0};
    for (std::size_t i = 1; i < path.p.size(); ++i)
        path.s.push_back(path.s.back() + (path.p[i] - path.p[i - 1]).norm());
    // Speed through each corner: pure pursuit rounds a corner of turning angle theta with a radius
    // of about L / (2 sin(theta / 2)); the lateral acceleration limit sets the speed there.
    const double L = params.lookahead;
    const double v_max =
        route.max_speed > 0 ? std::min(route.max_speed, params.max_speed) : params.max_speed;
    const double brake = 0.8 * params.max_decel;  // plan with a margin
    std::vector<double> v_corner(path.p.size(), v_max);
    for (std::size_t i = 1; i + 1 < path.p.size(); ++i) {
        const Eigen::Vector2d a = path.p[i] - path.p[i - 1], b = path.p[i + 1] - path.p[i];
        const double theta = std::abs(wrap(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x())));
        const double radius = L / (2 * std::sin(theta / 2) + 1e-9);
        v_corner[i] = std::min(
            {v_max, std::sqrt(params.max_lateral_accel * radius), params.max_yaw_rate * radius});
        if (theta > 2.0) v_corner[i] = 0.05;  // sharp turn: nearly stop, then turn on the spot
    }

    MotionState st;
    st.x = path.p[0].x();
    st.y = path.p[0].y();
    const Eigen::Vector2d first = path.p[1] - path.p[0];
    st.yaw = route.start_yaw ? *route.start_yaw : std::atan2(first.y(), first.x());
    const Eigen::Vector2d goal = path.p.back();
    const double dt = kDt;
    const double t_limit = params.still_time + 3 * path.length() / std::min(v_max, 0.3) + 120;
    double s_proj = 0;
    std::size_t seg = 0;
    bool turning_in_place = false;
    bool stopping = false;
    samples_.push_back(st);
    while (true) {
        const double t = st.t + dt;
        double v_des = 0, w_des = 0;
        if (t > params.still_time) {
            const Eigen::Vector2d pos(st.x, st.y);
            if (!stopping) {
                s_proj = std::max(s_proj, path.project(pos, seg, seg + 3));
                while (seg + 1 < path.p.size() - 1 && s_proj >= path.s[seg + 1]) ++seg;
                const double d_goal = (goal - pos).norm();
                // Near the goal only counts on the last leg: a route may pass its own goal
                // earlier (teaching's single run starts 2.2 m before it and stopped there).
                const bool last_leg = seg + 2 >= path.p.size();
                if ((last_leg && d_goal < params.goal_tolerance) ||
                    (s_proj >= path.length() - 1e-6 && d_goal < 3 * params.goal_tolerance)) {
                    stopping = true;
                } else {
                    const Eigen::Vector2d q = path.at(s_proj + L);
                    const Eigen::Vector2d to_q = q - pos;
                    const double alpha = wrap(std::atan2(to_q.y(), to_q.x()) - st.yaw);
                    const double l_eff = std::max(to_q.norm(), 0.05);
                    const double kappa = 2 * std::sin(alpha) / l_eff;
                    // Turn on the spot when the lookahead point is far off the heading.
                    if (std::abs(alpha) > (turning_in_place ? 0.15 : 1.0)) {
                        turning_in_place = true;
                    } else {
                        turning_in_place = false;
                    }
                    if (turning_in_place) {
                        v_des = 0;
                        const double w_stop =
                            std::sqrt(2 * 0.8 * params.max_yaw_accel * std::abs(alpha));
                        w_des = std::copysign(std::min(params.max_yaw_rate, w_stop), alpha);
                    } else {
                        v_des = v_max;
                        if (std::abs(kappa) > 1e-9) {
                            v_des = std::min({v_des,
                                              std::sqrt(params.max_lateral_accel / std::abs(kappa)),
                                              params.max_yaw_rate / std::abs(kappa)});
                        }
                        const double remaining = std::max(path.length() - s_proj, 0.0);
                        v_des = std::min(
                            v_des,
                            std::max(0.1,
                                     std::sqrt(2 * brake * (remaining > L ? remaining : d_goal))));
                        for (std::size_t i = seg + 1; i + 1 < path.p.size(); ++i) {
                            const double d = path.s[i] - s_proj - L / 2;
                            if (d > 15) break;
                            v_des = std::min(v_des,
                                             std::sqrt(v_corner[i] * v_corner[i] +
                                                       2 * brake * std::max(0.0, d)));
                        }
                        w_des = std::clamp(st.v * kappa, -params.max_yaw_rate, params.max_yaw_rate);
                    }
                }
            }
        }
        // Acceleration limits.
        st.v += std::clamp(v_des - st.v, -params.max_decel * dt, params.max_accel * dt);
        st.w += std::clamp(w_des - st.w, -params.max_yaw_accel * dt, params.max_yaw_accel * dt);
        const double yaw_mid = st.yaw + 0.5 * st.w * dt;
        st.x += st.v * std::cos(yaw_mid) * dt;
        st.y += st.v * std::sin(yaw_mid) * dt;
        st.yaw += st.w * dt;
        st.s += st.v * dt;
        st.t = t;
        samples_.push_back(st);
        if (stopping && st.v < 1e-9 && std::abs(st.w) < 1e-9) break;
        if (t > t_limit)
            throw std::runtime_error(route.name + ": did not reach its last waypoint within " +
                                     std::to_string(static_cast<int>(t_limit)) +
                                     " s (check the route)");
    }
    // Stand still at the end as at the start.
    const MotionState last = samples_.back();
    for (int k = 1; k <= static_cast<int>(params.still_time / dt); ++k) {
        MotionState s2 = last;
        s2.t = last.t + k * dt;
        samples_.push_back(s2);
    }
}

MotionState RobotMotion::state(double t) const {
    const double u = std::clamp(t, 0.0, duration()) / kDt;
    const std::size_t i = std::min(static_cast<std::size_t>(u), samples_.size() - 2);
    const double f = u - static_cast<double>(i);
    const MotionState& a = samples_[i];
    const MotionState& b = samples_[i + 1];
    MotionState r;
    r.t = t;
    r.x = a.x + f * (b.x - a.x);
    r.y = a.y + f * (b.y - a.y);
    r.yaw = a.yaw + f * (b.yaw - a.yaw);
    r.v = a.v + f * (b.v - a.v);
    r.w = a.w + f * (b.w - a.w);
    r.s = a.s + f * (b.s - a.s);
    return r;
}

double RobotMotion::roll(double s) const {
    const double l = params_.bump_wavelength;
    return params_.bump_roll * (0.6 * std::sin(2 * M_PI * s / l + phase_[0]) +
                                0.4 * std::sin(2 * M_PI * s / (0.37 * l) + phase_[1]));
}

double RobotMotion::pitch(double s) const {
    const double l = 0.83 * params_.bump_wavelength;
    return params_.bump_pitch * (0.6 * std::sin(2 * M_PI * s / l + phase_[2]) +
                                 0.4 * std::sin(2 * M_PI * s / (0.41 * l) + phase_[3]));
}

mrpt::poses::CPose3D RobotMotion::T_world_robot(double t) const {
    const MotionState s = state(t);
    return mrpt::poses::CPose3D(s.x, s.y, floor_z_, s.yaw, pitch(s.s), roll(s.s));
}

Eigen::Isometry3d RobotMotion::isoWorldRobot(double t) const {
    const MotionState s = state(t);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    // Same convention as CPose3D(x, y, z, yaw, pitch, roll): R = Rz(yaw) Ry(pitch) Rx(roll).
    T.linear() = (Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch(s.s), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll(s.s), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(s.x, s.y, floor_z_);
    return T;
}

double RobotMotion::topSpeed() const {
    double v = 0;
    for (const auto& s : samples_) v = std::max(v, s.v);
    return v;
}

core::Trajectory sampleTrajectory(const RobotMotion& m,
                                  const mrpt::poses::CPose3D& T_robot_frame,
                                  double t0,
                                  double period) {
    core::Trajectory traj;
    const auto n = static_cast<std::size_t>(std::floor(m.duration() / period + 1e-9));
    for (std::size_t k = 0; k <= n; ++k) {
        const double t = static_cast<double>(k) * period;
        traj.push_back(t0 + t, m.T_world_robot(t) + T_robot_frame);
    }
    return traj;
}

}  // namespace coopmap::sim
