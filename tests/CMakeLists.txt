# SPDX-License-Identifier: BSD-3-Clause
# Cross-module and end-to-end tests (black-box tests of the coopmap binary among them).
file(GLOB e2e_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
coopmap_add_test(coopmap_e2e_tests SOURCES ${e2e_srcs} DEPS coopmap::apps)
target_compile_definitions(coopmap_e2e_tests PRIVATE COOPMAP_VERSION="${PROJECT_VERSION}")
add_dependencies(coopmap_e2e_tests coopmap)
target_link_libraries(coopmap_e2e_tests PRIVATE nlohmann_json::nlohmann_json coopmap_test_room_rawlog)
