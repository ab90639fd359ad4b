// SPDX-License-Identifier: BSD-3-Clause
// coopmap convert: pcap (VLP-16) and CARMEN logs -> MRPT rawlog.
#include <coopmap/io/carmen.h>
#include <coopmap/io/convert.h>
#include <coopmap/io/kitti.h>
#include <coopmap/io/rosbag.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdConvert(int argc, char** argv) {
    SubcommandLine cmd(
        "Convert a recording to an MRPT rawlog: a ROS 1 bag (PointCloud2 with ring/time/intensity, "
        "Imu, /tf_static sensor poses), a KITTI-style folder (.bin frames + times.txt, "
        "optional --imu CSV), a VLP-16 pcap (one CObservationVelodyneScan per "
        "turn, raw packets kept, capture times) or a CARMEN log (.clf/.log, .gz/.bz2: "
        "CObservation2DRangeScan + CObservationOdometry; the corrected poses of a *-corrected "
        "log go to OUT.gt.tum, never into the rawlog).");
    TCLAP::UnlabeledValueArg<std::string> input(
        "input", "recording to convert", false, "", "IN", cmd);
    TCLAP::ValueArg<std::string> out(
        "o", "output", "rawlog to write", false, "", "OUT.rawlog", cmd);
    TCLAP::ValueArg<std::string> label(
        "l", "label", "sensor label (default VLP16 / from config)", false, "", "LABEL", cmd);
    TCLAP::ValueArg<std::string> imu("",
                                     "imu",
                                     "KITTI folder: IMU CSV t,wx,wy,wz,ax,ay,az[,qx,qy,qz,qw]",
                                     false,
                                     "",
                                     "FILE.csv",
                                     cmd);
    TCLAP::ValueArg<double> time_offset("",
                                        "time-offset",
                                        "KITTI folder: [s] added to every stamp (times.txt from 0)",
                                        false,
                                        0.0,
                                        "S",
                                        cmd);
    TCLAP::ValueArg<std::string> lidar_topic(
        "", "lidar-topic", "bag: sensor_msgs/PointCloud2 topic", false, "", "TOPIC", cmd);
    TCLAP::ValueArg<std::string> imu_topic(
        "", "imu-topic", "bag: sensor_msgs/Imu topic", false, "", "TOPIC", cmd);
    TCLAP::ValueArg<std::string> base_frame("",
                                            "base-frame",
                                            "bag: robot frame of the /tf_static sensor poses",
                                            false,
                                            "base_link",
                                            "FRAME",
                                            cmd);
    TCLAP::SwitchArg verbose("v", "verbose", "print per-frame figures", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    if (input.getValue().empty() || out.getValue().empty()) {
        std::cerr << argv[0] << ": give IN and -o OUT.rawlog (--help for more)\n";
        return 2;
    }
    const AllParams params = config.load();
    const std::filesystem::path in = input.getValue();
    switch (io::detectFormat(in)) {
        case io::InputFormat::kPcap: {
            const auto r = io::convertPcap(in,
                                           out.getValue(),
                                           params.io_vlp16,
                                           label.getValue().empty() ? "VLP16" : label.getValue());
            std::size_t full = 0, kept = 0, nonzero = 0, returns = 0;
            for (std::size_t i = 0; i < r.turns.size(); ++i) {
                const auto& t = r.turns[i];
                if (verbose.getValue())
                    std::printf(
                        "turn %2zu  t=%.6f  packets=%3zu  returns=%6zu  nonzero=%6zu  "
                        "kept=%6zu%s\n",
                        i,
                        t.timestamp,
                        t.packets,
                        t.ours.returns,
                        t.ours.nonzero,
                        t.ours.kept,
                        t.complete ? "" : "  (partial)");
                if (!t.complete) continue;
                ++full;
                kept += t.ours.kept;
                nonzero += t.ours.nonzero;
                returns += t.ours.returns;
            }
            const double n = static_cast<double>(std::max<std::size_t>(full, 1));
            std::printf(
                "%s: %zu turns (%zu full) from %zu packets; per full turn: %.0f returns, "
                "%.0f non-zero, %.0f kept (min range %.2f m) -> %s\n",
                in.filename().c_str(),
                r.turns.size(),
                full,
                r.packets,
                static_cast<double>(returns) / n,
                static_cast<double>(nonzero) / n,
                static_cast<double>(kept) / n,
                params.io_vlp16.min_range,
                out.getValue().c_str());
            return 0;
        }
        case io::InputFormat::kCarmen: {
            auto cp = params.io_carmen;
            if (!label.getValue().empty()) cp.laser_label = label.getValue();
            const auto r = io::convertCarmen(in, out.getValue(), cp);
            std::printf(
                "%s: %s log, %zu scans (%zu-%zu beams), %zu ODOM; no return at >= %.2f m "
                "(%zu readings); %zu scan / %zu ODOM stamps repaired -> %s: %zu scans, %zu "
                "odometry",
                in.filename().c_str(),
                r.info.corrected ? "corrected" : "raw",
                r.info.scans,
                r.info.beams_min,
                r.info.beams_max,
                r.info.odometry,
                r.no_return_range,
                r.info.max_readings,
                r.timestamps_repaired,
                r.odometry_timestamps_repaired,
                out.getValue().c_str(),
                r.scans_written,
                r.odometry_written);
            if (r.odometry_reversed)
                std::printf(" (%zu ODOM increments turned backwards by tv < 0)",
                            r.odometry_reversed);
            if (r.truth_poses)
                std::printf(", truth %zu poses -> %s", r.truth_poses, r.truth_path.c_str());
            std::printf("\n");
            return 0;
        }
        case io::InputFormat::kKitti: {
            io::KittiOptions ko;
            if (!label.getValue().empty()) ko.lidar_label = label.getValue();
            ko.imu_csv = imu.getValue();
            ko.time_offset = time_offset.getValue();
            const auto r = io::convertKitti(in, out.getValue(), ko);
            std::printf("%s: %zu frames (%zu points), %zu IMU samples, stamps from %s -> %s\n",
                        in.c_str(),
                        r.frames,
                        r.points,
                        r.imu,
                        r.timestamps.c_str(),
                        out.getValue().c_str());
            return 0;
        }
        case io::InputFormat::kBag: {
            io::BagOptions bo;
            bo.lidar_topic = lidar_topic.getValue();
            bo.imu_topic = imu_topic.getValue();
            bo.base_frame = base_frame.getValue();
            if (!label.getValue().empty()) bo.lidar_label = label.getValue();
            const auto r = io::convertBag(in, out.getValue(), bo);
            for (const auto& n : r.notes)
                std::fprintf(stderr, "%s: note: %s\n", argv[0], n.c_str());
            std::printf("%s: %zu clouds from %s (%zu points), %zu IMU samples from %s -> %s\n",
                        in.filename().c_str(),
                        r.clouds,
                        r.lidar_topic.empty() ? "-" : r.lidar_topic.c_str(),
                        r.points,
                        r.imu,
                        r.imu_topic.empty() ? "-" : r.imu_topic.c_str(),
                        out.getValue().c_str());
            return 0;
        }
        case io::InputFormat::kRawlog:
            throw std::runtime_error(in.string() +
                                     ": already a rawlog (use `coopmap split` to cut it)");
        case io::InputFormat::kUnknown:
        default:
            throw std::runtime_error(in.string() +
                                     ": unknown format (expected .pcap, .clf/.log[.gz|.bz2])");
    }
}

}  // namespace coopmap::apps
