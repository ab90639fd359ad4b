// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

namespace {
using coopmap::test::runCoopmap;
using mrpt::poses::CPose3D;

TEST(CoopmapEval, TrajectoryAgainstTumTruthWritesMetrics) {
    const auto dir = coopmap::test::scratchDir("eval_cli");
    coopmap::core::Trajectory gt, est;
    for (int i = 0; i <= 200; ++i) {
        gt.push_back(0.1 * i, CPose3D(0.1 * i, 0, 0, 0, 0, 0));
        est.push_back(0.1 * i, CPose3D(0.101 * i, 0, 0, 0, 0, 0));  // 1 % too long
    }
    coopmap::io::saveTum(dir / "gt.tum", gt);
    coopmap::io::saveTum(dir / "est.tum", est);
    const auto r = runCoopmap("eval " + (dir / "est.tum").string() + " --truth " +
                              (dir / "gt.tum").string() + " -o " + (dir / "m.json").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream f(dir / "m.json");
    const auto j = nlohmann::json::parse(f);
    EXPECT_EQ(j["trajectory"]["matched_poses"], 201);
    EXPECT_NEAR(j["trajectory"]["endpoint_percent"].get<double>(), 1.0, 1e-6);
    EXPECT_NEAR(j["trajectory"]["path_length_m"].get<double>(), 20.0, 1e-9);
    EXPECT_NEAR(j["trajectory"]["rpe_percent"].get<double>(), 1.0, 1e-6);
}

TEST(CoopmapEval, MissingOrBadFilesFailNamingTheFile) {
    const auto dir = coopmap::test::scratchDir("eval_cli_bad");
    std::ofstream(dir / "bad.tum") << "0 1 2\n";
    auto r = runCoopmap("eval " + (dir / "nope.tum").string() + " --truth " +
                        (dir / "bad.tum").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("nope.tum"), std::string::npos) << r.err;
    r = runCoopmap("eval " + (dir / "bad.tum").string() + " --truth " + (dir / "bad.tum").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("bad.tum:1"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "m.json"));
}

}  // namespace
