# SPDX-License-Identifier: BSD-3-Clause
# The logic of the `coopmap` program (apps/coopmap/main.cpp only calls runCoopmap).
coopmap_add_library(apps
  PUBLIC_DEPS coopmap::core coopmap::io coopmap::sim coopmap::localmap coopmap::features
    coopmap::similarity coopmap::merge coopmap::eval
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs coopmap::io_rosbag nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(coopmap_apps SYSTEM PRIVATE ${TCLAP_INCLUDE_DIR})
