// SPDX-License-Identifier: BSD-3-Clause
#include "commands.h"

namespace coopmap::apps {

AllParams ConfigArg::load() const {
    AllParams p;
    if (!arg.getValue().empty()) p.loadFromFile(arg.getValue());
    return p;
}

}  // namespace coopmap::apps
