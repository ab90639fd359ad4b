// SPDX-License-Identifier: BSD-3-Clause
// Tests on the real recordings of ../shared/data (sharedDataDir): one rule for a missing file.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

/// At the start of a test that reads the shared recording `file_or_folder`: when it is
/// missing, the test is skipped (a checkout without ../shared beside it; COOPMAP_SHARED_DATA
/// points elsewhere), or fails when the environment variable COOPMAP_REQUIRE_SHARED_DATA is set
/// (CI sets it: there the data must be found, a skip would hide a broken path).
#define COOPMAP_NEEDS_SHARED_DATA(file_or_folder)                                             \
    do {                                                                                      \
        const ::std::filesystem::path coopmap_needed_{(file_or_folder)};                      \
        if (!::std::filesystem::exists(coopmap_needed_)) {                                    \
            if (std::getenv("COOPMAP_REQUIRE_SHARED_DATA"))                                   \
                FAIL() << coopmap_needed_ << " missing (COOPMAP_REQUIRE_SHARED_DATA is set)"; \
            GTEST_SKIP() << coopmap_needed_                                                   \
                         << " missing: no shared recordings beside this checkout (set "       \
                            "COOPMAP_SHARED_DATA)";                                           \
        }                                                                                     \
    } while (0)
