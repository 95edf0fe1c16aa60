# Unit tests of the service's parts that need no DDS peer.
add_executable(service_tests
  client_registry_test.cpp
  scenario_commands_test.cpp
  server_options_test.cpp
  task_queue_test.cpp
)
target_include_directories(service_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(service_tests PRIVATE langground_service GTest::gtest_main)
gtest_discover_tests(service_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
