# SPDX-License-Identifier: BSD-3-Clause
# The simulator sits at the edge: its public API speaks MRPT observations (obs, maps).
coopmap_mrpt(mrpt_sim_deps obs maps io serialization)
coopmap_add_library(sim PUBLIC_DEPS coopmap::core coopmap::io ${mrpt_sim_deps}
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
