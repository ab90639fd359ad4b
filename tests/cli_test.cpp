// SPDX-License-Identifier: BSD-3-Clause
// Black-box tests of the coopmap program: help, version, unbuilt commands, parameters.
#include <coopmap/apps/all_params.h>
#include <coopmap/apps/cli.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

namespace {
using coopmap::test::runCoopmap;

std::string readFile(const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

TEST(CoopmapCli, HelpListsEverySubcommand) {
    const auto r = runCoopmap("--help");
    EXPECT_EQ(r.exit_code, 0);
    for (const char* name : {"simulate",
                             "info",
                             "convert",
                             "split",
                             "localmap",
                             "features",
                             "match",
                             "merge",
                             "run",
                             "eval",
                             "params"}) {
        EXPECT_NE(r.out.find(std::string("  ") + name + " "), std::string::npos) << name;
    }
}

TEST(CoopmapCli, VersionPrintsProjectVersion) {
    const auto r = runCoopmap("--version");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out, std::string("coopmap ") + COOPMAP_VERSION + "\n");
}

TEST(CoopmapCli, UnknownCommandExits2) {
    const auto r = runCoopmap("frobnicate");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("frobnicate"), std::string::npos);
}

TEST(CoopmapCli, UnbuiltCommandsSaySoAndExit2) {
    for (const auto& c : coopmap::apps::commands()) {
        if (c.run) continue;
        const auto r = runCoopmap(c.name);
        EXPECT_EQ(r.exit_code, 2) << c.name;
        EXPECT_NE(r.err.find("not implemented yet"), std::string::npos) << c.name << ": " << r.err;
    }
}

TEST(CoopmapCli, EveryBuiltCommandHasHelp) {
    for (const auto& c : coopmap::apps::commands()) {
        if (!c.run) continue;
        const auto r = runCoopmap(std::string(c.name) + " --help");
        EXPECT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
        EXPECT_NE(r.out.find("--config"), std::string::npos) << c.name;
    }
}

TEST(ParamsDump, MatchesCheckedInDefaultIni) {
    const auto r = runCoopmap("params --dump");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, readFile(coopmap::test::shareDir() / "default.ini"))
        << "share/coopmap/default.ini is stale: regenerate it with "
           "`build/bin/coopmap params --dump -o share/coopmap/default.ini`";
}

TEST(ParamsDump, RoundTripsThroughConfig) {
    const auto dir = coopmap::test::scratchDir("params_roundtrip");
    const auto dumped = runCoopmap("params --dump");
    ASSERT_EQ(dumped.exit_code, 0);
    // Change a value of every kind, then check that the file reloads to exactly itself.
    std::string edited = dumped.out;
    const auto set = [&](const std::string& key, const std::string& value) {
        const std::regex line("\\n" + key + "( *= *)[^ ]+");
        ASSERT_TRUE(std::regex_search(edited, line)) << key;
        edited = std::regex_replace(
            edited, line, "\n" + key + "$01" + value, std::regex_constants::format_first_only);
    };
    set("h_min", "1.25");
    set("num_thr", "12");
    std::ofstream(dir / "edited.ini") << edited;
    const auto back = runCoopmap("params --config " + (dir / "edited.ini").string());
    ASSERT_EQ(back.exit_code, 0) << back.err;
    // Exactly the two edited lines differ from the defaults, and they carry the new values.
    const auto lines = [](const std::string& text) {
        std::vector<std::string> out;
        std::istringstream is(text);
        for (std::string l; std::getline(is, l);) out.push_back(l);
        return out;
    };
    const auto a = lines(dumped.out), b = lines(back.out);
    ASSERT_EQ(a.size(), b.size());
    std::vector<std::string> changed;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i] != b[i]) changed.push_back(b[i]);
    ASSERT_EQ(changed.size(), 2u);
    EXPECT_TRUE(std::regex_search(changed[0], std::regex("^h_min +=  1\\.25 ")));
    EXPECT_TRUE(std::regex_search(changed[1], std::regex("^num_thr +=  12 ")));
    // And the effective INI is a fixed point of --config.
    std::ofstream(dir / "back.ini") << back.out;
    EXPECT_EQ(runCoopmap("params --config " + (dir / "back.ini").string()).out, back.out);
    coopmap::apps::AllParams p;
    p.loadFromFile(dir / "edited.ini");
    EXPECT_DOUBLE_EQ(p.extraction.h_min, 1.25);
    EXPECT_EQ(p.fitting.num_thr, 12);
    EXPECT_DOUBLE_EQ(p.fitting.column_angle_min, 80 * M_PI / 180);
}

TEST(ParamsConfig, BadFilesFailNamingFileSectionAndKey) {
    const auto dir = coopmap::test::scratchDir("params_bad");
    const auto check =
        [&](const std::string& name, const std::string& ini, std::vector<std::string> expect) {
            std::ofstream(dir / name) << ini;
            const auto r = runCoopmap("params --config " + (dir / name).string());
            EXPECT_EQ(r.exit_code, 1) << name;
            expect.push_back(name);
            for (const auto& e : expect) EXPECT_NE(r.err.find(e), std::string::npos) << r.err;
        };
    check("section.ini", "[featurs.fitting]\nnum_thr = 3\n", {"featurs.fitting"});
    check("key.ini", "[features.fitting]\nnum_th = 3\n", {"[features.fitting]", "num_th"});
    check("value.ini",
          "[features.extraction]\nh_min = tall\n",
          {"[features.extraction]", "h_min", "tall"});
    check("range.ini", "[features.extraction]\nz_min = 3\n", {"[features.extraction]", "z_min"});
    const auto missing = runCoopmap("params --config " + (dir / "nope.ini").string());
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("nope.ini"), std::string::npos) << missing.err;
}

TEST(ParamsDefaults, AreThePapers) {
    const coopmap::apps::AllParams p;
    // Table 2 of the paper.
    EXPECT_DOUBLE_EQ(p.extraction.z_min, 0.1);
    EXPECT_DOUBLE_EQ(p.extraction.z_max, 2.5);
    EXPECT_DOUBLE_EQ(p.extraction.h_min, 1.0);
    EXPECT_EQ(p.fitting.num_thr, 15);
    EXPECT_DOUBLE_EQ(p.fitting.line_error, 0.02);
    EXPECT_DOUBLE_EQ(p.fitting.circle_error, 0.1);
    EXPECT_DOUBLE_EQ(p.attribute.lambda + p.attribute.mu, 1.0);
    EXPECT_DOUBLE_EQ(p.topology.alpha, 0.4);
    EXPECT_EQ(p.mapping.keyframe_every, 10);
}

}  // namespace
