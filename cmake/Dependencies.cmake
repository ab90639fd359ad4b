# SPDX-License-Identifier: BSD-3-Clause
# The only file that calls find_package, and the only one that knows MRPT's target names.

set(COOPMAP_MRPT_MODULES system config io serialization math poses graphs graphslam obs maps slam topography opengl gui)
foreach(m ${COOPMAP_MRPT_MODULES})
  find_package(mrpt-${m} REQUIRED)
endforeach()

# coopmap_mrpt(<var> <module>...) sets <var> to the imported targets of those MRPT modules.
# MRPT 2.x names them mrpt::<module>, MRPT 3.x mrpt::mrpt_<module>.
function(coopmap_mrpt out)
  set(targets "")
  foreach(m ${ARGN})
    if(TARGET mrpt::${m})
      list(APPEND targets mrpt::${m})
    elseif(TARGET mrpt::mrpt_${m})
      list(APPEND targets mrpt::mrpt_${m})
    else()
      message(FATAL_ERROR "MRPT module '${m}' not found: run scripts/install-deps.sh")
    endif()
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)    # io: .gz CARMEN logs
find_package(BZip2 REQUIRED)   # io: .bz2 CARMEN logs

find_path(TCLAP_INCLUDE_DIR tclap/CmdLine.h REQUIRED)

# ROS 1 bags (optional): Debian's rosbag_storage, linked by name (find_package pulls ament, see
# MRPT_NOTES.md); its pluginlib/class_loader headers are the ROS 2 ones and need these paths.
set(COOPMAP_HAVE_ROSBAG ON)
set(COOPMAP_ROSBAG_LIBS "")
foreach(l rosbag_storage roscpp_serialization rostime cpp_common console_bridge class_loader)
  find_library(COOPMAP_LIB_${l} ${l})
  if(COOPMAP_LIB_${l})
    list(APPEND COOPMAP_ROSBAG_LIBS ${COOPMAP_LIB_${l}})
  else()
    set(COOPMAP_HAVE_ROSBAG OFF)
  endif()
endforeach()
find_path(COOPMAP_ROSBAG_INCLUDE rosbag/bag.h)
if(NOT COOPMAP_ROSBAG_INCLUDE)
  set(COOPMAP_HAVE_ROSBAG OFF)
endif()
set(COOPMAP_ROSBAG_INCLUDES /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils
  /usr/include/rcutils /usr/include/ament_index_cpp)
message(STATUS "coopmap: ROS 1 bag support: ${COOPMAP_HAVE_ROSBAG}")

if(COOPMAP_BUILD_VIEWER)
  find_package(wxWidgets REQUIRED COMPONENTS gl core base)
  find_package(OpenGL REQUIRED)
endif()

if(COOPMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(COOPMAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
