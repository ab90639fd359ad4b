# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.22)
project(coopmap VERSION 0.1.0 DESCRIPTION "Indoor multi-robot cooperative LiDAR mapping" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COOPMAP_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(COOPMAP_BUILD_BENCHMARKS "Build the Google Benchmark binaries" OFF)
option(COOPMAP_BUILD_VIEWER "Build coopmap-viewer (wxWidgets)" ON)
option(COOPMAP_WERROR "Treat warnings as errors" OFF)
option(COOPMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(CoopmapHelpers)

if(COOPMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/helpers)
endif()

add_subdirectory(libs)
add_subdirectory(apps)
if(COOPMAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(COOPMAP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(CMakePackageConfigHelpers)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/coopmapConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(EXPORT coopmapTargets NAMESPACE coopmap:: DESTINATION lib/cmake/coopmap)
install(FILES cmake/coopmapConfig.cmake ${CMAKE_BINARY_DIR}/coopmapConfigVersion.cmake
  DESTINATION lib/cmake/coopmap)
install(DIRECTORY share/coopmap DESTINATION share)
