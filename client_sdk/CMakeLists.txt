# The client SDK: public headers in include/langground/, no DDS types in them (the DDS side lives
# behind ClientCore in src/).
add_library(langground_client STATIC
  src/client.cpp
  src/client_core.cpp
  src/embedded_server.cpp
  src/env.cpp
  src/errors.cpp
  src/scenarios.cpp
  src/vector_env.cpp
)
target_include_directories(langground_client
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR})
# The embedded server needs the service; users only see the SDK headers.
target_link_libraries(langground_client PRIVATE langground_service PUBLIC Threads::Threads)
set_target_properties(langground_client PROPERTIES POSITION_INDEPENDENT_CODE ON)

# langground-ctl: server status and scenario administration from the command line.
add_executable(langground-ctl tools/ctl_main.cpp)
target_link_libraries(langground-ctl PRIVATE langground_client)
target_include_directories(langground-ctl PRIVATE ${PROJECT_SOURCE_DIR})  # the shared flag parser
