// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/test/helpers.h"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace coopmap::test {
namespace fs = std::filesystem;

fs::path dataDir() { return COOPMAP_TEST_DATA_DIR; }
fs::path shareDir() { return COOPMAP_SOURCE_DIR "/share/coopmap"; }

fs::path sharedDataDir() {
    if (const char* env = std::getenv("COOPMAP_SHARED_DATA")) return env;
    return fs::weakly_canonical(fs::path(COOPMAP_SOURCE_DIR) / ".." / "shared" / "data");
}

fs::path scratchDir(const std::string& name) {
    const fs::path dir = fs::path(COOPMAP_BINARY_DIR) / "test_scratch" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

namespace {
std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}
}  // namespace

RunResult runCoopmap(const std::string& args) {
    static int counter = 0;
    const fs::path dir = fs::path(COOPMAP_BINARY_DIR) / "test_scratch" / "_runs";
    fs::create_directories(dir);
    const std::string stem = std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const fs::path out = dir / (stem + ".out"), err = dir / (stem + ".err");
    const std::string cmd = std::string(COOPMAP_BINARY_DIR "/bin/coopmap ") + args + " >" +
                            out.string() + " 2>" + err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
}

std::string quoted(const fs::path& p) {
    std::string s;
    s.append(1, '\'').append(p.string()).append(1, '\'');
    return s;
}

std::string joinArgs(std::initializer_list<std::string> words) {
    std::string s;
    for (const auto& w : words) s.append(s.empty() ? "" : " ").append(w);
    return s;
}

}  // namespace coopmap::test
