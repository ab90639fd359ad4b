// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>

namespace {
using mrpt::poses::CPose3D;

TEST(Tum, RoundTripsPoses) {
    coopmap::core::Trajectory tr;
    tr.push_back(1700000000.123456, CPose3D(1.5, -2.25, 0.85, 2.9, 0.01, -0.02));
    tr.push_back(1700000000.223456, CPose3D(1.6, -2.20, 0.85, -3.1, -0.01, 0.03));
    const auto path = coopmap::test::scratchDir("tum") / "t.tum";
    coopmap::io::saveTum(path, tr);
    const auto back = coopmap::io::loadTum(path);
    ASSERT_EQ(back.size(), tr.size());
    for (std::size_t i = 0; i < tr.size(); ++i) {
        EXPECT_DOUBLE_EQ(back[i].t, tr[i].t);
        const CPose3D d = back[i].pose - tr[i].pose;
        EXPECT_LT(d.norm(), 1e-12);
        EXPECT_LT(std::abs(d.yaw()) + std::abs(d.pitch()) + std::abs(d.roll()), 1e-12);
    }
}

TEST(Tum, MalformedLineNamesFileAndLine) {
    const auto path = coopmap::test::scratchDir("tum_bad") / "bad.tum";
    std::ofstream(path) << "# header\n0 0 0 0 0 0 0 1\n1 2 3\n";
    try {
        (void)coopmap::io::loadTum(path);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("bad.tum:3"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)coopmap::io::loadTum(path.parent_path() / "missing.tum"),
                 std::runtime_error);
}

}  // namespace
