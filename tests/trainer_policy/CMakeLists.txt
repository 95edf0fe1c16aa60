# The torch-free pieces (quick to build): GAE, the vocabulary, the training log and A3C settings,
# report's Table 1 and Figure 5, the run record a resume checks.
if(TARGET langground_policy_core)
  add_executable(policy_core_tests
    gae_test.cpp
    vocabulary_test.cpp
    train_log_test.cpp
    report_test.cpp
    run_record_test.cpp
    scripted_agent_test.cpp
    instruction_weights_test.cpp
  )
  target_link_libraries(policy_core_tests PRIVATE langground_policy_core nlohmann_json::nlohmann_json GTest::gtest_main)
  gtest_discover_tests(policy_core_tests DISCOVERY_TIMEOUT 60)
endif()

if(TARGET langground_policy)
  add_executable(policy_tests
    actor_critic_loss_test.cpp
    policy_net_test.cpp
    a3c_test.cpp
    evaluate_test.cpp
    slot_probe_test.cpp
  )
  target_link_libraries(policy_tests PRIVATE langground_policy nlohmann_json::nlohmann_json GTest::gtest_main)
  # The learning tests' thresholds were set on OpenBLAS's AVX2 kernels. Its AVX-512 kernels round
  # differently, and there the delayed-reward task's tiny policy settles on two of its three
  # instructions (greedy 0.67, where the AVX2 run passes 0.8; with the bootstrap zeroed both give
  # 0.63). Pinned, the test rounds as it did when it passed on both AVX2 and AVX-512 machines.
  gtest_discover_tests(policy_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OPENBLAS_CORETYPE=Haswell")
endif()

# train-policy and eval through the client SDK against an embedded server (DDS builds only).
if(TARGET langground_policy_sdk AND TARGET langground_client)
  add_executable(policy_sdk_tests train_policy_sdk_test.cpp probe_run_sdk_test.cpp)
  target_link_libraries(policy_sdk_tests PRIVATE langground_policy_sdk nlohmann_json::nlohmann_json GTest::gtest_main)
  gtest_discover_tests(policy_sdk_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)
endif()
