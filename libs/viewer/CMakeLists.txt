# SPDX-License-Identifier: BSD-3-Clause
# The viewer's logic (issue 9): the review data (no display needed) and the wx/MRPT-GUI window.
# wxWidgets flags are not passed on by mrpt::gui (MRPT_NOTES), hence the explicit wx linkage.
coopmap_mrpt(mrpt_viewer_deps gui opengl)
include(${wxWidgets_USE_FILE})
coopmap_add_library(viewer
  PUBLIC_DEPS coopmap::apps ${mrpt_viewer_deps} ${wxWidgets_LIBRARIES} OpenGL::GL
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_include_directories(coopmap_viewer SYSTEM PRIVATE ${TCLAP_INCLUDE_DIR})
if(COOPMAP_BUILD_TESTS)
  target_link_libraries(coopmap_viewer_tests PRIVATE coopmap_test_room_rawlog nlohmann_json::nlohmann_json)
endif()

# The real window under a virtual X server (xvfb-run; Mesa's software OpenGL).
if(COOPMAP_BUILD_TESTS)
  find_program(XVFB_RUN xvfb-run)
  add_executable(coopmap_viewer_gui_tests gui_tests/viewer_gui_test.cpp)
  target_include_directories(coopmap_viewer_gui_tests PRIVATE tests)
  target_link_libraries(coopmap_viewer_gui_tests PRIVATE coopmap::viewer coopmap_test_room_rawlog
    GTest::gtest_main nlohmann_json::nlohmann_json)
  coopmap_set_warnings(coopmap_viewer_gui_tests)
  add_dependencies(coopmap_viewer_gui_tests coopmap-viewer)
  if(XVFB_RUN)
    foreach(t ViewerWindow.SliderHeatmapClickAndAcceptWriteTheMerge
        ViewerScripted.ScreenshotShowsTheCloudAndTheHeatmaps ViewerScripted.BadFolderFailsNamingIt)
      add_test(NAME ${t} COMMAND ${XVFB_RUN} -a -s "-screen 0 1600x1000x24"
        $<TARGET_FILE:coopmap_viewer_gui_tests> --gtest_filter=${t})
      set_tests_properties(${t} PROPERTIES TIMEOUT 180
        ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;COOPMAP_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
    endforeach()
  else()
    message(WARNING "xvfb-run not found: the viewer's window tests are not registered")
  endif()
endif()
