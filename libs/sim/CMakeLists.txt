# SPDX-License-Identifier: BSD-3-Clause
coopmap_mrpt(mrpt_sim_deps obs maps)
coopmap_add_library(sim PUBLIC_DEPS coopmap::core coopmap::io PRIVATE_DEPS ${mrpt_sim_deps}
  nlohmann_json::nlohmann_json)
