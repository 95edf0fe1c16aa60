find_package(GTest REQUIRED)
include(GoogleTest)

# Each module's tests live in a folder that mirrors it. LANGGROUND_TEST_DIRS narrows the set
# (e.g. -DLANGGROUND_TEST_DIRS="sim;trainer_policy") for a faster edit-build-test loop.
set(LANGGROUND_TEST_DIRS "sim;render;service;client_sdk;trainer;trainer_policy;integration;bench"
    CACHE STRING "Test folders to build")
foreach(dir ${LANGGROUND_TEST_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
