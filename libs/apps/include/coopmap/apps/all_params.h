// SPDX-License-Identifier: BSD-3-Clause
// Every stage's parameters, with the INI section each one lives in.
#pragma once

#include <coopmap/eval/params.h>
#include <coopmap/features/params.h>
#include <coopmap/io/params.h>
#include <coopmap/localmap/params.h>
#include <coopmap/merge/params.h>
#include <coopmap/sim/params.h>
#include <coopmap/similarity/params.h>

#include <filesystem>
#include <string>

namespace coopmap::apps {

/// All parameters of coopmap, one struct per stage, defaults from the paper.
struct AllParams {
    io::Vlp16Params io_vlp16;
    io::CarmenParams io_carmen;
    sim::LidarModelParams sim_lidar;
    sim::ImuModelParams sim_imu;
    sim::MotionParams sim_motion;
    sim::TruthParams sim_truth;
    localmap::OdometryParams odometry;
    localmap::MappingParams mapping;
    localmap::ScanOdometry2DParams odometry_2d;
    features::ExtractionParams extraction;
    features::FittingParams fitting;
    similarity::DescriptorParams descriptor;
    similarity::AttributeParams attribute;
    similarity::TopologyParams topology;
    similarity::IcpEvalParams icp;
    merge::MergeParams merge;
    merge::RefineParams refine;
    eval::EvalParams eval;
    eval::FittingEvalParams eval_features;

    /// Calls `v(section_name, params)` for every stage, in INI order.
    template <class V>
    void forEachSection(V&& v) {
        v("io.vlp16", io_vlp16);
        v("io.carmen", io_carmen);
        v("sim.lidar", sim_lidar);
        v("sim.imu", sim_imu);
        v("sim.motion", sim_motion);
        v("sim.truth", sim_truth);
        v("localmap.odometry", odometry);
        v("localmap.mapping", mapping);
        v("localmap.odometry_2d", odometry_2d);
        v("features.extraction", extraction);
        v("features.fitting", fitting);
        v("similarity.descriptor", descriptor);
        v("similarity.attribute", attribute);
        v("similarity.topology", topology);
        v("similarity.icp", icp);
        v("merge", merge);
        v("merge.refine", refine);
        v("eval", eval);
        v("eval.features", eval_features);
    }

    /// Overrides the values given in the INI text; throws core::ParamError on an unknown section,
    /// an unknown key or a bad value (naming them).
    void loadFromIni(const std::string& ini_text);
    /// As loadFromIni, from a file; errors name the file. A missing file is an error.
    void loadFromFile(const std::filesystem::path& path);
    /// The full INI (every section and key, with comments).
    [[nodiscard]] std::string toIni() const;
};

}  // namespace coopmap::apps
