# SPDX-License-Identifier: BSD-3-Clause
coopmap_mrpt(mrpt_core_deps poses config system math)
coopmap_add_library(core PUBLIC_DEPS Eigen3::Eigen ${mrpt_core_deps})
target_compile_definitions(coopmap_core PRIVATE COOPMAP_VERSION="${PROJECT_VERSION}")
