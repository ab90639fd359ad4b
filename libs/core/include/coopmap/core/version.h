// SPDX-License-Identifier: BSD-3-Clause
#pragma once

namespace coopmap::core {
/// The project version, "MAJOR.MINOR.PATCH".
const char* version();
}  // namespace coopmap::core
