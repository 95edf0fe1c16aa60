# Torch-free tests (dataset, collector, flags): quick to build and run.
add_executable(trainer_core_tests
  dataset_test.cpp
  collector_test.cpp
  cli_args_test.cpp
  interrupt_test.cpp
  output_dir_test.cpp
)
target_link_libraries(trainer_core_tests PRIVATE langground_trainer_core GTest::gtest_main)
gtest_discover_tests(trainer_core_tests DISCOVERY_TIMEOUT 30)

# Model tests on tiny sizes (LibTorch).
add_executable(trainer_model_tests
  filterbank_test.cpp
  draw_pointwise_test.cpp
  draw_model_test.cpp
  dense_gemm_test.cpp
  step_linear_test.cpp
  training_test.cpp
)
target_link_libraries(trainer_model_tests PRIVATE langground_trainer_models GTest::gtest_main)
target_include_directories(trainer_model_tests PRIVATE ${LANGGROUND_DNNL_INCLUDE_DIR})
target_compile_definitions(trainer_model_tests PRIVATE
  LANGGROUND_TRAIN_BIN="$<TARGET_FILE:langground-train>")
add_dependencies(trainer_model_tests langground-train)
gtest_discover_tests(trainer_model_tests DISCOVERY_TIMEOUT 60)

# collect through the client SDK against an embedded server (DDS builds only).
if(TARGET langground_client)
  add_executable(trainer_sdk_tests sdk_collect_test.cpp connection_test.cpp local_frame_source.cpp)
  target_link_libraries(trainer_sdk_tests PRIVATE langground_trainer_sdk langground_render GTest::gtest_main)
  gtest_discover_tests(trainer_sdk_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
endif()
