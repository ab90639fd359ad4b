// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/rawlog.h>
#include <coopmap/io/to_observation.h>
#include <gtest/gtest.h>

namespace {

TEST(ToObservation, ScanRoundTripsThroughTheReaderConversion) {
    coopmap::core::ScanFrame s;
    s.timestamp = 1234.5;
    s.sensor_label = "LASER";
    s.T_robot_sensor = mrpt::poses::CPose3D(0.1, 0, 0.3, 0, 0, 0);
    s.aperture = M_PI;
    s.angle_start = -M_PI / 2;
    s.max_range = 30;
    for (int i = 0; i < 181; ++i) {
        s.ranges.push_back(1.0f + 0.01f * static_cast<float>(i));
        s.valid.push_back(i % 7 != 0);
    }
    const auto obs = coopmap::io::toObservation(s);
    const auto back = coopmap::io::toSample(*obs);
    ASSERT_TRUE(back.has_value());
    const auto& b = std::get<coopmap::core::ScanFrame>(*back);
    EXPECT_EQ(b.ranges, s.ranges);
    EXPECT_EQ(b.valid, s.valid);
    EXPECT_NEAR(b.angle_start, s.angle_start, 1e-6);
    EXPECT_NEAR(b.aperture, s.aperture, 1e-6);
    EXPECT_NEAR(b.timestamp, s.timestamp, 1e-6);
    EXPECT_EQ(b.T_robot_sensor, s.T_robot_sensor);
}

}  // namespace
