# SPDX-License-Identifier: BSD-3-Clause
# The viewer's logic (issue 9): the review data (no display needed) and the wx/MRPT-GUI window.
# wxWidgets flags are not passed on by mrpt::gui (MRPT_NOTES), hence the explicit wx linkage.
coopmap_mrpt(mrpt_viewer_deps gui opengl)
include(${wxWidgets_USE_FILE})
coopmap_add_library(viewer
  PUBLIC_DEPS coopmap::apps ${mrpt_viewer_deps} ${wxWidgets_LIBRARIES} OpenGL::GL
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_include_directories(coopmap_viewer SYSTEM PRIVATE ${TCLAP_INCLUDE_DIR})
