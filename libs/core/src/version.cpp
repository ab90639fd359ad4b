// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/core/version.h"

namespace coopmap::core {
const char* version() { return COOPMAP_VERSION; }
}  // namespace coopmap::core
