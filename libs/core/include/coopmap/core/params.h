// SPDX-License-Identifier: BSD-3-Clause
// Parameter structs: one field list, strict INI loading, exact saving, unknown-key detection.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrpt::config {
class CConfigFileBase;
}

namespace coopmap::core {

/// Thrown for a bad parameter file or value; the message names section, key and value.
class ParamError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// A parameter struct lists its fields once, in `template <class V> void visit(V& v)`, by calling
/// `v.field("key", member, "comment")` or `v.angle("key", member_rad, "comment")` (stored in
/// radians, written in degrees). loadParams/saveParams/knownKeys derive everything from that list.
template <class P>
concept VisitableParams = requires(P p) {
    p.validate();
};

/// Strict text -> value conversions (the whole token must parse; MRPT's read_* accept "1.5xyz").
double parseDouble(std::string_view text);
std::int64_t parseInt(std::string_view text);
bool parseBool(std::string_view text);
/// Shortest decimal text that parses back to exactly the same double.
std::string formatDouble(double v);

namespace detail {
/// Reads the raw value of a key with the trailing `//` or `#` comment removed; empty = absent.
bool readRaw(const mrpt::config::CConfigFileBase& c,
             const std::string& section,
             const std::string& key,
             std::string& out);
void writeRaw(mrpt::config::CConfigFileBase& c,
              const std::string& section,
              const std::string& key,
              const std::string& value,
              const std::string& comment);
[[noreturn]] void throwBadValue(const std::string& section,
                                const std::string& key,
                                const std::string& value,
                                const std::string& why);
void checkKeys(const mrpt::config::CConfigFileBase& c,
               const std::string& section,
               const std::vector<std::string>& known);

struct Loader {
    const mrpt::config::CConfigFileBase& c;
    const std::string& section;

    template <class T>
    void field(const char* key, T& value, const char* /*comment*/ = "") {
        std::string raw;
        if (!readRaw(c, section, key, raw)) return;
        try {
            if constexpr (std::same_as<T, bool>) {
                value = parseBool(raw);
            } else if constexpr (std::integral<T>) {
                const auto v = parseInt(raw);
                if (!std::in_range<T>(v)) throw ParamError("out of range");
                value = static_cast<T>(v);
            } else if constexpr (std::floating_point<T>) {
                value = static_cast<T>(parseDouble(raw));
            } else {
                value = raw;
            }
        } catch (const std::exception& e) {
            throwBadValue(section, key, raw, e.what());
        }
    }
    void angle(const char* key, double& rad, const char* comment = "") {
        double deg = rad * 180.0 / M_PI;
        field(key, deg, comment);
        rad = deg * M_PI / 180.0;
    }
};

struct Saver {
    mrpt::config::CConfigFileBase& c;
    const std::string& section;

    template <class T>
    void field(const char* key, const T& value, const char* comment = "") {
        std::string text;
        if constexpr (std::same_as<T, bool>) {
            text = value ? "true" : "false";
        } else if constexpr (std::integral<T>) {
            text = std::to_string(value);
        } else if constexpr (std::floating_point<T>) {
            text = formatDouble(static_cast<double>(value));
        } else {
            text = value;
        }
        writeRaw(c, section, key, text, comment);
    }
    void angle(const char* key, const double& rad, const char* comment = "") {
        // Round to 1e-9 deg so that 80 deg is written as 80, not 79.99999999999999.
        const double deg = std::round(rad * 180.0 / M_PI * 1e9) / 1e9;
        field(key, deg, comment);
    }
};

struct KeyLister {
    std::vector<std::string> keys;
    template <class T>
    void field(const char* key, const T&, const char* = "") {
        keys.emplace_back(key);
    }
    void angle(const char* key, const double&, const char* = "") { keys.emplace_back(key); }
};
}  // namespace detail

/// The keys a parameter struct knows, in declaration order.
// visit() is non-const so one list serves loading too; the savers below only read through it.
template <class P>
std::vector<std::string> knownKeys(const P& p) {
    detail::KeyLister l;
    const_cast<P&>(p).visit(l);
    return l.keys;
}

/// Loads `p` from `section`: missing keys keep their value, unknown keys and unparsable or invalid
/// values throw ParamError naming section, key and value.
template <class P>
void loadParams(P& p, const mrpt::config::CConfigFileBase& c, const std::string& section) {
    detail::checkKeys(c, section, knownKeys(p));
    detail::Loader l{c, section};
    p.visit(l);
    try {
        p.validate();
    } catch (const std::invalid_argument& e) {
        throw ParamError("[" + section + "] " + e.what());
    }
}

/// Writes every field of `p` to `section` (exact values, angles in degrees, with comments).
template <class P>
void saveParams(const P& p, mrpt::config::CConfigFileBase& c, const std::string& section) {
    detail::Saver s{c, section};
    const_cast<P&>(p).visit(s);
}

/// For validate(): throws std::invalid_argument("key = value: why") unless `ok`.
template <class T>
void require(bool ok, const char* key, const T& value, const char* why) {
    if (ok) return;
    std::ostringstream os;
    os << key << " = " << value << ": " << why;
    throw std::invalid_argument(os.str());
}

}  // namespace coopmap::core

/// Declares the loadFrom/saveTo members that STYLE.md asks of every parameter struct.
#define COOPMAP_PARAMS_IO()                                                             \
    void loadFrom(const mrpt::config::CConfigFileBase& c, const std::string& section) { \
        ::coopmap::core::loadParams(*this, c, section);                                 \
    }                                                                                   \
    void saveTo(mrpt::config::CConfigFileBase& c, const std::string& section) const {   \
        ::coopmap::core::saveParams(*this, c, section);                                 \
    }
