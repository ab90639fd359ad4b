# SPDX-License-Identifier: BSD-3-Clause
# coopmap_set_warnings(), coopmap_add_library(), coopmap_add_module_tests(), coopmap_add_test().

function(coopmap_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wconversion -pedantic
    -Wno-sign-conversion)
  if(COOPMAP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(COOPMAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
      -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# coopmap_add_library(<module> [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Builds libs/<module>/src/*.cpp into target coopmap_<module> (alias coopmap::<module>), with the
# public headers in libs/<module>/include/coopmap/<module>/.
function(coopmap_add_library module)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  set(target coopmap_${module})
  add_library(${target} ${srcs})
  add_library(coopmap::${module} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${module} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_definitions(${target} PRIVATE
    COOPMAP_SHARE_DIR="${PROJECT_SOURCE_DIR}/share/coopmap")
  coopmap_set_warnings(${target})
  install(TARGETS ${target} EXPORT coopmapTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
  if(COOPMAP_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    coopmap_add_module_tests(${module})
  endif()
endfunction()

# All libs/<module>/tests/*_test.cpp of a module become one GoogleTest binary, each TEST a ctest.
function(coopmap_add_module_tests module)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  if(NOT test_srcs)
    return()
  endif()
  coopmap_add_test(coopmap_${module}_tests SOURCES ${test_srcs} DEPS coopmap::${module})
endfunction()

# coopmap_add_test(<name> SOURCES ... DEPS ...): a GoogleTest binary registered with ctest.
function(coopmap_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} coopmap_test_helpers GTest::gtest_main
    GTest::gmock)
  coopmap_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "COOPMAP_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
endfunction()
