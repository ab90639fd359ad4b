// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/core/params.h"

#include <mrpt/config/CConfigFileBase.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <set>

namespace coopmap::core {
namespace {
std::string_view trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}
std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char ch) {
        return static_cast<char>(std::tolower(ch));
    });
    return out;
}
}  // namespace

double parseDouble(std::string_view text) {
    const auto t = trim(text);
    double v = 0;
    const auto* end = t.data() + t.size();
    auto [ptr, ec] = std::from_chars(t.data(), end, v);
    if (t.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
        throw ParamError("not a finite number");
    return v;
}

std::int64_t parseInt(std::string_view text) {
    const auto t = trim(text);
    std::int64_t v = 0;
    const auto* end = t.data() + t.size();
    auto [ptr, ec] = std::from_chars(t.data(), end, v);
    if (t.empty() || ec != std::errc() || ptr != end) throw ParamError("not an integer");
    return v;
}

bool parseBool(std::string_view text) {
    const auto t = lower(trim(text));
    if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
    if (t == "false" || t == "0" || t == "no" || t == "off") return false;
    throw ParamError("not a boolean (true/false)");
}

std::string formatDouble(double v) {
    char buf[64];
    auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
    if (ec != std::errc()) throw std::runtime_error("formatDouble failed");
    return {buf, ptr};
}

namespace detail {
bool readRaw(const mrpt::config::CConfigFileBase& c,
             const std::string& section,
             const std::string& key,
             std::string& out) {
    if (!c.keyExists(section, key)) return false;
    std::string raw = c.read_string(section, key, "");
    for (const char* marker : {"//", "#"}) {
        if (const auto pos = raw.find(marker); pos != std::string::npos) raw.erase(pos);
    }
    out = std::string(trim(raw));
    return true;
}

void writeRaw(mrpt::config::CConfigFileBase& c,
              const std::string& section,
              const std::string& key,
              const std::string& value,
              const std::string& comment) {
    c.write(section, key, value, 28, 12, comment);
}

void throwBadValue(const std::string& section,
                   const std::string& key,
                   const std::string& value,
                   const std::string& why) {
    throw ParamError("[" + section + "] " + key + " = '" + value + "': " + why);
}

void checkKeys(const mrpt::config::CConfigFileBase& c,
               const std::string& section,
               const std::vector<std::string>& known) {
    if (!c.sectionExists(section)) return;
    std::set<std::string> known_lower;
    for (const auto& k : known) known_lower.insert(lower(k));
    std::vector<std::string> given;
    c.getAllKeys(section, given);
    for (const auto& k : given) {
        if (!known_lower.count(lower(k))) {
            std::string list;
            for (const auto& kk : known) list += (list.empty() ? "" : ", ") + kk;
            throw ParamError("[" + section + "] unknown key '" + k + "' (known: " + list + ")");
        }
    }
}
}  // namespace detail
}  // namespace coopmap::core
