// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/core/params.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <limits>

namespace {
using coopmap::core::ParamError;

struct DemoParams {
    double gap = 0.2;
    int count = 8;
    bool flag = true;
    double angle = 80 * M_PI / 180;
    std::string name = "x";

    template <class V>
    void visit(V& v) {
        v.field("gap", gap, "[m] a gap");
        v.field("count", count);
        v.field("flag", flag);
        v.angle("angle", angle, "[deg]");
        v.field("name", name);
    }
    void validate() const { coopmap::core::require(gap > 0, "gap", gap, "must be > 0"); }
    COOPMAP_PARAMS_IO()
};

DemoParams load(const std::string& ini) {
    mrpt::config::CConfigFileMemory c(ini);
    DemoParams p;
    p.loadFrom(c, "demo");
    return p;
}

std::string errorOf(const std::string& ini) {
    try {
        load(ini);
    } catch (const ParamError& e) {
        return e.what();
    }
    return "";
}

TEST(LoadParams, IniOverridesOnlyGivenKeys) {
    const auto p = load("[demo]\ngap = 0.5\n");
    EXPECT_DOUBLE_EQ(p.gap, 0.5);
    EXPECT_EQ(p.count, DemoParams{}.count);
    EXPECT_DOUBLE_EQ(p.angle, DemoParams{}.angle);
}

TEST(LoadParams, AnglesAreDegreesInTheIni) {
    const auto p = load("[demo]\nangle = 90\n");
    EXPECT_NEAR(p.angle, M_PI / 2, 1e-15);
}

TEST(LoadParams, TrailingCommentIsIgnored) {
    EXPECT_EQ(load("[demo]\ncount = 12   // twelve\n").count, 12);
    EXPECT_EQ(load("[demo]\ncount = 13 # thirteen\n").count, 13);
}

TEST(LoadParams, UnknownKeyThrowsNamingSectionAndKey) {
    const auto msg = errorOf("[demo]\ngpa = 0.5\n");
    EXPECT_NE(msg.find("[demo]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("gpa"), std::string::npos) << msg;
}

TEST(LoadParams, UnparsableValuesThrowNamingKeyAndValue) {
    // MRPT's read_double("1.5xyz") gives 1.5 and read_int("2.7") gives 2: we refuse both.
    for (const char* ini : {"[demo]\ngap = 1.5xyz\n",
                            "[demo]\ngap = abc\n",
                            "[demo]\ncount = 2.7\n",
                            "[demo]\nflag = maybe\n",
                            "[demo]\ngap = nan\n",
                            "[demo]\ncount = 99999999999\n"}) {
        const auto msg = errorOf(ini);
        ASSERT_FALSE(msg.empty()) << ini;
        EXPECT_NE(msg.find("[demo]"), std::string::npos) << msg;
    }
    EXPECT_NE(errorOf("[demo]\ngap = 1.5xyz\n").find("1.5xyz"), std::string::npos);
}

TEST(LoadParams, InvalidValueFailsValidateWithSection) {
    const auto msg = errorOf("[demo]\ngap = -1\n");
    EXPECT_NE(msg.find("[demo] gap = -1"), std::string::npos) << msg;
}

TEST(SaveParams, RoundTripsExactly) {
    DemoParams p;
    p.gap = 0.1 + 0.2;  // not representable in 6 decimals
    p.count = -3;
    p.flag = false;
    p.angle = 0.123456789012345;
    p.name = "abc";
    mrpt::config::CConfigFileMemory c;
    p.saveTo(c, "demo");
    std::string text;
    c.getContent(text);
    const auto q = load(text);
    EXPECT_EQ(q.gap, p.gap);
    EXPECT_EQ(q.count, p.count);
    EXPECT_EQ(q.flag, p.flag);
    EXPECT_NEAR(q.angle, p.angle, 1e-11);  // degrees are rounded to 1e-9
    EXPECT_EQ(q.name, p.name);
}

TEST(SaveParams, WritesRoundDegrees) {
    mrpt::config::CConfigFileMemory c;
    DemoParams{}.saveTo(c, "demo");
    std::string text;
    c.getContent(text);  // MRPT keeps padded keys unreadable until the text is parsed again
    const mrpt::config::CConfigFileMemory back(text);
    EXPECT_EQ(back.read_string("demo", "angle", ""), "80");
}

TEST(KnownKeys, ListsFieldsInOrder) {
    const auto keys = coopmap::core::knownKeys(DemoParams{});
    EXPECT_EQ(keys, (std::vector<std::string>{"gap", "count", "flag", "angle", "name"}));
}

TEST(ParseDouble, ShortestTextRoundTrips) {
    for (double v : {0.1, 1e-300, 123456.789, -0.0, 2.5}) {
        EXPECT_EQ(coopmap::core::parseDouble(coopmap::core::formatDouble(v)), v);
    }
    EXPECT_EQ(coopmap::core::formatDouble(0.15), "0.15");
}

}  // namespace
