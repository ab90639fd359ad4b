# SPDX-License-Identifier: BSD-3-Clause
add_library(coopmap_test_helpers STATIC helpers.cpp room2d.cpp)
target_include_directories(coopmap_test_helpers PUBLIC include)
target_link_libraries(coopmap_test_helpers PUBLIC GTest::gtest coopmap_core)
target_compile_definitions(coopmap_test_helpers PRIVATE
  COOPMAP_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  COOPMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COOPMAP_BINARY_DIR="${PROJECT_BINARY_DIR}")
coopmap_set_warnings(coopmap_test_helpers)
# The synthetic room as a rawlog (needs io): for the e2e and viewer tests.
add_library(coopmap_test_room_rawlog STATIC room_rawlog.cpp)
target_link_libraries(coopmap_test_room_rawlog PUBLIC coopmap_test_helpers coopmap_io)
coopmap_set_warnings(coopmap_test_room_rawlog)
