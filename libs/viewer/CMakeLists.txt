# SPDX-License-Identifier: BSD-3-Clause
# The viewer's logic (issue 9). Until it has sources it is an interface target that carries the
# GUI dependencies (wxWidgets flags are not passed on by mrpt::gui, see MRPT_NOTES).
coopmap_mrpt(mrpt_viewer_deps gui opengl)
include(${wxWidgets_USE_FILE})
add_library(coopmap_viewer INTERFACE)
add_library(coopmap::viewer ALIAS coopmap_viewer)
target_link_libraries(coopmap_viewer INTERFACE coopmap::apps ${mrpt_viewer_deps}
  ${wxWidgets_LIBRARIES} OpenGL::GL)
