# SPDX-License-Identifier: BSD-3-Clause
# Observations and rawlog streams are part of io's API (obs, maps); the rest is private.
coopmap_mrpt(mrpt_io_public obs maps)
coopmap_mrpt(mrpt_io_private io serialization)
coopmap_add_library(io PUBLIC_DEPS coopmap::core ${mrpt_io_public} PRIVATE_DEPS ${mrpt_io_private}
  ZLIB::ZLIB BZip2::BZip2 nlohmann_json::nlohmann_json)

# ROS 1 bags in their own target, so that only the programs that read bags link ROS.
add_library(coopmap_io_rosbag ${CMAKE_CURRENT_SOURCE_DIR}/rosbag/rosbag.cpp)
add_library(coopmap::io_rosbag ALIAS coopmap_io_rosbag)
# C++17: the ROS 1 message headers use std::allocator<T>::rebind, removed in C++20.
set_target_properties(coopmap_io_rosbag PROPERTIES EXPORT_NAME io_rosbag POSITION_INDEPENDENT_CODE ON
  CXX_STANDARD 17)
target_link_libraries(coopmap_io_rosbag PUBLIC coopmap::io)
coopmap_set_warnings(coopmap_io_rosbag)
if(COOPMAP_HAVE_ROSBAG)
  target_compile_definitions(coopmap_io_rosbag PRIVATE COOPMAP_HAVE_ROSBAG=1)
  target_include_directories(coopmap_io_rosbag SYSTEM PRIVATE ${COOPMAP_ROSBAG_INCLUDES})
  target_link_libraries(coopmap_io_rosbag PRIVATE ${COOPMAP_ROSBAG_LIBS})
endif()
install(TARGETS coopmap_io_rosbag EXPORT coopmapTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
if(COOPMAP_BUILD_TESTS AND COOPMAP_HAVE_ROSBAG)
  # Writes bags with rosbag_storage, so C++17 like the library.
  coopmap_add_test(coopmap_io_rosbag_tests SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rosbag/rosbag_test.cpp
    DEPS coopmap_io_rosbag ${COOPMAP_ROSBAG_LIBS} ${mrpt_io_private})
  set_target_properties(coopmap_io_rosbag_tests PROPERTIES CXX_STANDARD 17)
  target_include_directories(coopmap_io_rosbag_tests SYSTEM PRIVATE ${COOPMAP_ROSBAG_INCLUDES})
  add_dependencies(coopmap_io_rosbag_tests coopmap)  # black-box test of `coopmap convert x.bag`
endif()
