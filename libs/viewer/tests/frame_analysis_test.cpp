// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/frame_analysis.h"

#include <coopmap/apps/match_job.h>
#include <gtest/gtest.h>

#include "coopmap/viewer/review_data.h"
#include "review_fixture.h"

namespace {
using namespace coopmap::viewer;

TEST(AnalyzeKeyframe, GivesTheDescriptorsCoopmapMatchUses) {
    const auto dir = test::reviewFixture();
    coopmap::apps::AllParams params;
    const auto robot = loadRobot(dir / "a.localmap", params.mapping.keyframe_every);
    const auto expected = coopmap::apps::loadKeyframeDescriptors(dir / "a.localmap", params);
    ASSERT_EQ(expected.size(), robot.keyframes.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        const auto a = analyzeKeyframe(robot.keyframes[i], params);
        EXPECT_EQ(a.descriptor.G, expected[i].G) << i;
        EXPECT_EQ(a.descriptor.grid.masks, expected[i].grid.masks) << i;
        EXPECT_EQ(a.descriptor.points.size(), expected[i].points.size()) << i;
        EXPECT_EQ(a.features.G, expected[i].G) << i;
    }
}

TEST(KeyframeCloud, OnePointPerValidReturnAndAPicture) {
    const auto dir = test::reviewFixture();
    coopmap::apps::AllParams params;
    const auto robot = loadRobot(dir / "a.localmap", 10);
    const auto& kf = robot.keyframes.front();
    const auto cloud = keyframeCloud(kf);
    EXPECT_EQ(cloud.size(), std::get<coopmap::core::ScanFrame>(kf.data).points().size());
    const auto img = drawFrameAnalysis(kf, analyzeKeyframe(kf, params), params, 300);
    EXPECT_GT(img.width, 300);
    EXPECT_EQ(img.rgb.size(), static_cast<std::size_t>(img.width) * img.height * 3);
    // Not a blank page: some pixels are coloured (features) besides white and greys.
    std::size_t coloured = 0;
    for (std::size_t i = 0; i < img.rgb.size(); i += 3)
        coloured += img.rgb[i] != img.rgb[i + 1] || img.rgb[i + 1] != img.rgb[i + 2];
    EXPECT_GT(coloured, 100u);
}

}  // namespace
