# SPDX-License-Identifier: BSD-3-Clause
# Scan registration shared by the local maps, the similarity ICP stage and merging.
coopmap_mrpt(mrpt_registration_deps maps)
coopmap_add_library(registration PUBLIC_DEPS coopmap::core PRIVATE_DEPS ${mrpt_registration_deps})
