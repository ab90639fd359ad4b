# SPDX-License-Identifier: BSD-3-Clause
coopmap_add_library(eval PUBLIC_DEPS coopmap::core coopmap::io coopmap::features coopmap::sim PRIVATE_DEPS nlohmann_json::nlohmann_json)
