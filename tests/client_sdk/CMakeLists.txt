# SDK tests against an embedded (in-process) server over DDS.
add_executable(client_sdk_tests client_sdk_test.cpp running_time_wait_test.cpp)
target_include_directories(client_sdk_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(client_sdk_tests PRIVATE langground_client langground_sim GTest::gtest_main)
gtest_discover_tests(client_sdk_tests DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120 ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
