# SPDX-License-Identifier: BSD-3-Clause
coopmap_mrpt(mrpt_localmap_deps maps slam graphs graphslam)
coopmap_add_library(localmap PUBLIC_DEPS coopmap::core coopmap::registration PRIVATE_DEPS ${mrpt_localmap_deps})
