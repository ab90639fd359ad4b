// SPDX-License-Identifier: BSD-3-Clause
// Properties that every parameter struct of every stage must have.
#include <coopmap/apps/all_params.h>
#include <gtest/gtest.h>

namespace {
using coopmap::apps::AllParams;

TEST(AllParams, EveryKeyRejectsGarbageNamingSectionKeyAndValue) {
    AllParams all;
    int checked = 0;
    all.forEachSection([&](const std::string& section, auto& p) {
        for (const auto& key : coopmap::core::knownKeys(p)) {
            AllParams fresh;
            try {
                fresh.loadFromIni("[" + section + "]\n" + key + " = @@bogus@@\n");
                // Only string-valued keys may accept arbitrary text.
                ADD_FAILURE() << "[" << section << "] " << key << " accepted garbage";
            } catch (const coopmap::core::ParamError& e) {
                const std::string msg = e.what();
                EXPECT_NE(msg.find("[" + section + "]"), std::string::npos) << msg;
                EXPECT_NE(msg.find(key), std::string::npos) << msg;
                EXPECT_NE(msg.find("@@bogus@@"), std::string::npos) << msg;
            }
            ++checked;
        }
    });
    EXPECT_GT(checked, 50);
}

TEST(AllParams, DefaultsValidateAndSectionsAreUnique) {
    AllParams all;
    std::set<std::string> sections;
    all.forEachSection([&](const std::string& section, auto& p) {
        EXPECT_NO_THROW(p.validate()) << section;
        EXPECT_TRUE(sections.insert(section).second) << "duplicate section " << section;
    });
}

TEST(AllParams, KeysOutsideSectionsAreErrors) {
    AllParams all;
    EXPECT_THROW(all.loadFromIni("z_min = 0.3\n"), coopmap::core::ParamError);
}

}  // namespace
