// SPDX-License-Identifier: BSD-3-Clause
// A real, small review folder for the viewer's tests: two robots' 2D local maps of the synthetic
// room (libs/apps localmap) and their match (libs/apps match), built once per test binary.
#pragma once

#include <coopmap/apps/localmap_job.h>
#include <coopmap/apps/match_job.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/room_rawlog.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace coopmap::viewer::test {

/// The folder holding a.localmap, b.localmap and match/ (built on first use, one per process:
/// ctest runs the tests in parallel processes; removed at exit).
inline std::filesystem::path reviewFixture() {
    struct Fixture {
        std::filesystem::path dir;
        ~Fixture() {
            std::error_code ec;
            std::filesystem::remove_all(dir, ec);
        }
    };
    static const Fixture fixture{[] {
        const auto d = coopmap::test::scratchDir("viewer_fixture_" + std::to_string(::getpid()));
        // Robot A drives along y = 0, robot B along y = 0.4 from x = 3, each in its own frame.
        std::vector<mrpt::poses::CPose2D> pa, pb;
        for (double x = 0; x <= 8.0; x += 0.1) pa.emplace_back(x, 0.0, 0.05);
        for (double x = 3; x <= 9.5; x += 0.1) pb.emplace_back(x, 0.4, -0.15);
        coopmap::test::writeRoomRawlog(d / "a.rawlog", d / "a.gt.tum", pa, 5);
        coopmap::test::writeRoomRawlog(d / "b.rawlog", d / "b.gt.tum", pb, 6);
        apps::AllParams p;
        p.attribute.keep_fraction = 1;  // two dozen keyframes: every pair reaches the topology
        (void)apps::runLocalMap(d / "a.rawlog", d / "a.localmap", p);
        (void)apps::runLocalMap(d / "b.rawlog", d / "b.localmap", p);
        (void)apps::runMatch(d / "a.localmap", d / "b.localmap", d / "match", p);
        return d;
    }()};
    return fixture.dir;
}

}  // namespace coopmap::viewer::test
