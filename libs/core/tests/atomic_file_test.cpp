// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/core/atomic_file.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>

namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) {
    std::ifstream f(p);
    return {std::istreambuf_iterator<char>(f), {}};
}

TEST(WriteFileAtomically, FailureKeepsThePreviousFile) {
    const auto dir = coopmap::test::scratchDir("atomic_file");
    const auto path = dir / "out.txt";
    coopmap::core::writeTextFileAtomically(path, "first");
    EXPECT_THROW(coopmap::core::writeFileAtomically(path,
                                                    [](const fs::path& tmp) {
                                                        std::ofstream(tmp) << "half";
                                                        throw std::runtime_error("boom");
                                                    }),
                 std::runtime_error);
    EXPECT_EQ(read(path), "first");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1)
        << "the temporary file was left behind";
    coopmap::core::writeTextFileAtomically(path, "second");
    EXPECT_EQ(read(path), "second");
}

}  // namespace
