# SPDX-License-Identifier: BSD-3-Clause
# One Google Benchmark binary per bench/<module>_bench.cpp (make bench).
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE coopmap::apps benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE COOPMAP_BENCH_COOPMAP_EXE="$<TARGET_FILE:coopmap>")
  coopmap_set_warnings(${name})
endforeach()
