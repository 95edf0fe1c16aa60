# langground_render: WAD assets, the shared camera and lighting model, the software backend and,
# when built with EGL, the OpenGL backend. The core does not depend on OpenCV (only the CLI does).
add_library(langground_render STATIC
  wad.cpp
  assets.cpp
  camera.cpp
  software_renderer.cpp
  renderer.cpp
)
target_include_directories(langground_render PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(langground_render PRIVATE LANGGROUND_WAD_PATH="${LANGGROUND_WAD_PATH}")
target_link_libraries(langground_render PUBLIC langground_sim)
set_target_properties(langground_render PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- EGL backend (egl_*.cpp: headless OpenGL 3.3 core through EGL + glvnd) -----------------------
# Built when enabled and its sources are present; LANGGROUND_HAVE_EGL (PUBLIC) tells the factory
# and the tests that make_egl_renderer() exists. Without it, Backend::kEgl throws "built without EGL".
if(LANGGROUND_WITH_EGL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/egl_renderer.cpp)
  set(OpenGL_GL_PREFERENCE GLVND)
  find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
  file(GLOB LANGGROUND_EGL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/egl_*.cpp)
  target_sources(langground_render PRIVATE ${LANGGROUND_EGL_SOURCES})
  target_link_libraries(langground_render PRIVATE OpenGL::EGL OpenGL::OpenGL Threads::Threads)
  target_compile_definitions(langground_render PUBLIC LANGGROUND_HAVE_EGL=1)
endif()

# --- CLI: build/bin/langground-render ----------------------------------------------------------
add_executable(langground-render tools/render_main.cpp)
target_link_libraries(langground-render PRIVATE langground_render ${OpenCV_LIBS})
