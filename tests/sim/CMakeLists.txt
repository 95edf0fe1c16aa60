add_executable(sim_tests
  scenario_test.cpp
  kinematics_test.cpp
  episode_test.cpp
  scenario_store_test.cpp
)
target_link_libraries(sim_tests PRIVATE langground_sim GTest::gtest_main)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 30)
