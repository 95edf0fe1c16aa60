cmake_minimum_required(VERSION 3.16)
project(langground VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LANGGROUND_WITH_EGL "Build the EGL/OpenGL render backend" ON)
option(LANGGROUND_WITH_DDS "Build the DDS server and client SDK" ON)
option(LANGGROUND_WITH_TRAINER "Build the LibTorch trainer" ON)
option(LANGGROUND_WITH_TESTS "Build the tests" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra)

# Where the built-in scenario data and the Freedoom WAD live, baked in as defaults
# (both can be overridden at run time).
set(LANGGROUND_DATA_DIR ${CMAKE_SOURCE_DIR}/server/sim/data)
set(LANGGROUND_WAD_PATH /usr/share/games/doom/freedoom2.wad CACHE FILEPATH "Freedoom IWAD")

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)

add_subdirectory(server)
if(LANGGROUND_WITH_DDS AND EXISTS ${CMAKE_SOURCE_DIR}/idl/CMakeLists.txt)
  add_subdirectory(idl)
  add_subdirectory(client_sdk)
endif()
if(LANGGROUND_WITH_TRAINER AND NOT LANGGROUND_WITH_DDS)
  message(FATAL_ERROR "The trainer reaches its envs through the client SDK: LANGGROUND_WITH_TRAINER "
                      "needs LANGGROUND_WITH_DDS=ON")
endif()
if(LANGGROUND_WITH_TRAINER AND EXISTS ${CMAKE_SOURCE_DIR}/trainer/CMakeLists.txt)
  # At the top so that the imported Torch targets are visible to trainer/ and tests/ alike.
  find_package(Torch REQUIRED)
  find_package(BLAS REQUIRED)
  # oneDNN (LibTorch's own dependency) runs the models' dense GEMMs; Debian: libdnnl-dev.
  find_path(LANGGROUND_DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.h)
  find_library(LANGGROUND_DNNL_LIBRARY dnnl)
  if(NOT LANGGROUND_DNNL_INCLUDE_DIR OR NOT LANGGROUND_DNNL_LIBRARY)
    message(FATAL_ERROR "oneDNN not found (oneapi/dnnl/dnnl.h, libdnnl): install libdnnl-dev "
                        "(deploy/install-deps.sh does), or configure with -DLANGGROUND_WITH_TRAINER=OFF")
  endif()
  add_subdirectory(trainer)
endif()
if(LANGGROUND_WITH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
