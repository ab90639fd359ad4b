// SPDX-License-Identifier: BSD-3-Clause
// Black-box tests of `coopmap convert`, `coopmap info` and `coopmap split`.
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {
using coopmap::test::runCoopmap;
const auto& q = coopmap::test::quoted;
const auto& args = coopmap::test::joinArgs;
namespace fs = std::filesystem;

fs::path einride() { return coopmap::test::sharedDataDir() / "vlp16/einride_indoor_static.pcap"; }

TEST(CoopmapConvert, Pcap_ReportsTurnsAndWritesRawlog) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    const auto dir = coopmap::test::scratchDir("cli_convert_pcap");
    const auto r = runCoopmap(args({"convert", q(einride()), "-o", q(dir / "e.rawlog")}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("14 turns (12 full) from 1000 packets"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("28928 returns"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(dir / "e.rawlog"));
    const auto i = runCoopmap(args({"info", q(dir / "e.rawlog")}));
    ASSERT_EQ(i.exit_code, 0) << i.err;
    EXPECT_NE(i.out.find("CObservationVelodyneScan"), std::string::npos) << i.out;
    EXPECT_NE(i.out.find("14"), std::string::npos);
}

TEST(CoopmapConvert, BadInputsExitNonZeroNamingTheFile) {
    const auto dir = coopmap::test::scratchDir("cli_convert_bad");
    std::ofstream(dir / "x.bin") << "garbage";
    auto r = runCoopmap(args({"convert", q(dir / "x.bin"), "-o", q(dir / "x.rawlog")}));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("x.bin"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("unknown format"), std::string::npos) << r.err;
    r = runCoopmap(args({"convert", q(dir / "missing.pcap"), "-o", q(dir / "m.rawlog")}));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("missing.pcap"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.rawlog"));
    EXPECT_FALSE(fs::exists(dir / "m.rawlog"));
}

TEST(CoopmapInfo, Pcap_PerSensorFigures) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    const auto r = runCoopmap(args({"info", q(einride())}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("VLP-16 turn"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("12 full turns"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("IMU: none"), std::string::npos) << r.out;
}

TEST(CoopmapInfo, CorrectedCarmen_SaysGroundTruth) {
    COOPMAP_NEEDS_SHARED_DATA(coopmap::test::sharedDataDir() / "real2d");
    const auto r = runCoopmap(
        args({"info", q(coopmap::test::sharedDataDir() / "real2d/aces-corrected.log.gz")}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("CARMEN corrected"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("440"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("50.00 m"), std::string::npos) << r.out;
}

}  // namespace

namespace {
TEST(CoopmapSplit, RealAcesHalvesWithCorrectedTruth) {
    COOPMAP_NEEDS_SHARED_DATA(coopmap::test::sharedDataDir() / "real2d");
    const auto dir = coopmap::test::scratchDir("cli_split_aces");
    const auto data = coopmap::test::sharedDataDir() / "real2d";
    const auto r = runCoopmap(args({"split",
                                    q(data / "aces.clf.bz2"),
                                    "--ranges",
                                    "0:3687,3687:",
                                    "--truth",
                                    q(data / "aces-corrected.log.gz"),
                                    "-o",
                                    q(dir)}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("7374 'LASER' frames, 440 with truth"), std::string::npos) << r.out;
    for (const char* f :
         {"robot_1.rawlog", "robot_2.rawlog", "robot_1.gt.tum", "robot_2.gt.tum", "truth.json"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    const auto i = runCoopmap(args({"info", q(dir / "robot_2.rawlog")}));
    ASSERT_EQ(i.exit_code, 0) << i.err;
    EXPECT_NE(i.out.find("CObservation2DRangeScan"), std::string::npos) << i.out;
    EXPECT_NE(i.out.find("CObservationOdometry"), std::string::npos) << i.out;
}

TEST(CoopmapSplit, BadRangeExitsNonZero) {
    COOPMAP_NEEDS_SHARED_DATA(coopmap::test::sharedDataDir() / "real2d");
    const auto dir = coopmap::test::scratchDir("cli_split_bad");
    const auto r =
        runCoopmap(args({"split",
                         q(coopmap::test::sharedDataDir() / "vlp16/einride_indoor_static.pcap"),
                         "--ranges",
                         "5:2",
                         "-o",
                         q(dir)}));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_FALSE(fs::exists(dir / "truth.json"));
}
}  // namespace
