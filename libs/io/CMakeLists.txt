# SPDX-License-Identifier: BSD-3-Clause
# Observations and rawlog streams are part of io's API (obs, maps); the rest is private.
coopmap_mrpt(mrpt_io_public obs maps)
coopmap_mrpt(mrpt_io_private io serialization)
coopmap_add_library(io PUBLIC_DEPS coopmap::core ${mrpt_io_public} PRIVATE_DEPS ${mrpt_io_private} ZLIB::ZLIB BZip2::BZip2
  nlohmann_json::nlohmann_json)
