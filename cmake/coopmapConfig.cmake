# SPDX-License-Identifier: BSD-3-Clause
include(CMakeFindDependencyMacro)
foreach(m poses obs maps slam config io serialization math system topography)
  find_dependency(mrpt-${m})
endforeach()
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(OpenCV COMPONENTS core imgproc imgcodecs)
find_dependency(nlohmann_json)
include(${CMAKE_CURRENT_LIST_DIR}/coopmapTargets.cmake)
