# The DDS simulation service (library, used by the server executable and by the SDK's embedded
# mode) and the langground-server executable.
add_library(langground_service STATIC
  client_registry.cpp
  dds_participant.cpp
  env_session.cpp
  id_filter.cpp
  log.cpp
  scenario_art.cpp
  scenario_commands.cpp
  server.cpp
  server_dispatch.cpp
  server_workers.cpp
  server_options.cpp
  wire_types.cpp
)
target_include_directories(langground_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(langground_service
  PUBLIC langground_idl langground_sim langground_render Threads::Threads)
set_target_properties(langground_service PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(langground-server server_main.cpp)
target_link_libraries(langground-server PRIVATE langground_service)
