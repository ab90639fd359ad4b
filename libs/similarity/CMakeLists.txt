# SPDX-License-Identifier: BSD-3-Clause
coopmap_add_library(similarity PUBLIC_DEPS coopmap::features coopmap::registration
  PRIVATE_DEPS Threads::Threads)
