# SPDX-License-Identifier: BSD-3-Clause
coopmap_mrpt(mrpt_io_deps obs maps io serialization)
coopmap_add_library(io PUBLIC_DEPS coopmap::core PRIVATE_DEPS ${mrpt_io_deps})
