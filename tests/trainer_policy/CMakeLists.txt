if(TARGET langground_policy)
  add_executable(policy_tests
    gae_test.cpp
    actor_critic_loss_test.cpp
    vocabulary_test.cpp
    policy_net_test.cpp
    a3c_test.cpp
    evaluate_test.cpp
    slot_probe_test.cpp
  )
  target_link_libraries(policy_tests PRIVATE langground_policy GTest::gtest_main)
  gtest_discover_tests(policy_tests DISCOVERY_TIMEOUT 60)
endif()
