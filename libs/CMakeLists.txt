# SPDX-License-Identifier: BSD-3-Clause
# Modules, bottom to top. A module may only depend on modules added before it.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(localmap)
add_subdirectory(features)
add_subdirectory(similarity)
add_subdirectory(merge)
add_subdirectory(eval)
add_subdirectory(apps)
if(COOPMAP_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
