# SPDX-License-Identifier: BSD-3-Clause
coopmap_mrpt(mrpt_merge_deps poses graphs graphslam)
coopmap_add_library(merge PUBLIC_DEPS coopmap::similarity PRIVATE_DEPS ${mrpt_merge_deps})
