find_package(GTest REQUIRED)
include(GoogleTest)

# Each module's tests live in a folder that mirrors it.
foreach(dir sim render service client_sdk trainer integration bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
