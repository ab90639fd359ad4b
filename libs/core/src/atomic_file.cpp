// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/core/atomic_file.h"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace coopmap::core {

void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& write) {
    namespace fs = std::filesystem;
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    fs::path tmp = path;
    tmp += ".tmp." + std::to_string(::getpid());
    try {
        write(tmp);
        if (!fs::exists(tmp)) throw std::runtime_error("nothing was written");
        fs::rename(tmp, path);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
}

void writeTextFileAtomically(const std::filesystem::path& path, std::string_view content) {
    writeFileAtomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream f(tmp, std::ios::binary);
        f.write(content.data(), static_cast<std::streamsize>(content.size()));
        f.close();
        if (!f) throw std::runtime_error("cannot write " + path.string());
    });
}

}  // namespace coopmap::core
