# SPDX-License-Identifier: BSD-3-Clause
add_subdirectory(coopmap)
if(COOPMAP_BUILD_VIEWER)
  add_subdirectory(coopmap-viewer)
endif()
