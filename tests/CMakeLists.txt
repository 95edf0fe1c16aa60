find_package(GTest REQUIRED)
include(GoogleTest)

# Each module's tests live in a folder that mirrors it. LANGGROUND_TEST_DIRS narrows the set
# (e.g. -DLANGGROUND_TEST_DIRS="sim;trainer_policy") for a faster edit-build-test loop.
set(LANGGROUND_TEST_DIRS "sim;render;service;client_sdk;trainer;trainer_policy;integration;bench"
    CACHE STRING "Test folders to build")
set(needs_dds service client_sdk integration)
set(needs_trainer trainer trainer_policy)
foreach(dir ${LANGGROUND_TEST_DIRS})
  if(NOT LANGGROUND_WITH_DDS AND dir IN_LIST needs_dds)
    continue()
  endif()
  if(NOT LANGGROUND_WITH_TRAINER AND dir IN_LIST needs_trainer)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
