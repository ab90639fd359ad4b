// SPDX-License-Identifier: BSD-3-Clause
// Properties that every parameter struct of every stage must have.
#include <coopmap/apps/all_params.h>
#include <gtest/gtest.h>

namespace {
using coopmap::apps::AllParams;

/// The keys whose values are numbers or booleans (text-valued keys may hold any text).
struct NonTextKeys {
    std::vector<std::string> keys;
    template <class T>
    void field(const char* key, const T&, const char* = "") {
        if constexpr (!std::is_same_v<T, std::string>) keys.emplace_back(key);
    }
    void angle(const char* key, const double&, const char* = "") { keys.emplace_back(key); }
};

TEST(AllParams, EveryKeyRejectsGarbageNamingSectionKeyAndValue) {
    AllParams all;
    int checked = 0;
    all.forEachSection([&](const std::string& section, auto& p) {
        NonTextKeys lister;
        p.visit(lister);
        for (const auto& key : lister.keys) {
            AllParams fresh;
            try {
                fresh.loadFromIni("[" + section + "]\n" + key + " = @@bogus@@\n");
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
