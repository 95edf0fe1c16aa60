set(RENDER_TEST_SOURCES
  wad_test.cpp
  assets_test.cpp
  camera_lighting_test.cpp
  sprite_projection_test.cpp
  software_renderer_test.cpp
  fidelity_test.cpp
  cli_test.cpp
)

# --- EGL backend tests -------------------------------------------------------------------------
# Files named egl_*_test.cpp in this folder join render_tests when the EGL backend is built
# (server/render/CMakeLists.txt defines LANGGROUND_HAVE_EGL on langground_render then).
if(LANGGROUND_WITH_EGL AND EXISTS ${PROJECT_SOURCE_DIR}/server/render/egl_renderer.cpp)
  file(GLOB RENDER_EGL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/egl_*_test.cpp)
  # The allocation check replaces the global operator new, so it gets an executable of its own.
  list(FILTER RENDER_EGL_TEST_SOURCES EXCLUDE REGEX "egl_no_alloc_test\\.cpp$")
  list(APPEND RENDER_TEST_SOURCES ${RENDER_EGL_TEST_SOURCES})
  add_executable(egl_no_alloc_tests egl_no_alloc_test.cpp)
  target_link_libraries(egl_no_alloc_tests PRIVATE langground_render GTest::gtest_main)
  target_compile_definitions(egl_no_alloc_tests PRIVATE
    LANGGROUND_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(egl_no_alloc_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
  # Throughput of both backends (not a test): egl_render_bench [--frames N] [--sizes WxH,...]
  add_executable(egl_render_bench egl_bench.cpp)
  target_link_libraries(egl_render_bench PRIVATE langground_render)
endif()

add_executable(render_tests ${RENDER_TEST_SOURCES})
target_link_libraries(render_tests PRIVATE langground_render ${OpenCV_LIBS} Threads::Threads GTest::gtest_main)
target_compile_definitions(render_tests PRIVATE
  LANGGROUND_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LANGGROUND_TEST_BUILTIN_WAD="${LANGGROUND_WAD_PATH}"
  LANGGROUND_RENDER_CLI="$<TARGET_FILE:langground-render>")
add_dependencies(render_tests langground-render)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

# Replaces global operator new to count allocations, hence an executable of its own.
add_executable(render_alloc_tests software_no_alloc_test.cpp)
target_link_libraries(render_alloc_tests PRIVATE langground_render GTest::gtest_main)
target_compile_definitions(render_alloc_tests PRIVATE LANGGROUND_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(render_alloc_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

# Throughput measurement (not a test): render_bench [frames]
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE langground_render)
target_compile_definitions(render_bench PRIVATE LANGGROUND_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
