# SPDX-License-Identifier: BSD-3-Clause
add_executable(coopmap-viewer main.cpp)
target_link_libraries(coopmap-viewer PRIVATE coopmap::viewer)
coopmap_set_warnings(coopmap-viewer)
install(TARGETS coopmap-viewer RUNTIME DESTINATION bin)
