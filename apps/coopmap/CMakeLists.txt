# SPDX-License-Identifier: BSD-3-Clause
add_executable(coopmap main.cpp)
target_link_libraries(coopmap PRIVATE coopmap::apps)
coopmap_set_warnings(coopmap)
install(TARGETS coopmap RUNTIME DESTINATION bin)
