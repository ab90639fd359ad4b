# SPDX-License-Identifier: BSD-3-Clause
coopmap_mrpt(mrpt_similarity_deps maps slam)
coopmap_add_library(similarity PUBLIC_DEPS coopmap::features PRIVATE_DEPS ${mrpt_similarity_deps})
