# Phase 2: grounding policies, A3C, evaluation, the results table.
# Torch-free pieces in their own small library (fast to compile).
add_library(langground_policy_core STATIC
  vocabulary.cpp
  a3c_config.cpp
  gae.cpp
  scripted_agent.cpp
  instruction_weights.cpp
  json_file.cpp
  report.cpp
  run_lock.cpp
  run_record.cpp
  train_log.cpp
  update_rounds.cpp
)
target_include_directories(langground_policy_core PUBLIC ${PROJECT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/client_sdk/include)
target_link_libraries(langground_policy_core PUBLIC opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE langground_sim langground_trainer_core nlohmann_json::nlohmann_json)

# LibTorch parts (each TU ~15 s to compile).
add_library(langground_policy STATIC
  policy_net.cpp
  observation.cpp
  actor_critic_loss.cpp
  policy_checkpoint.cpp
  a3c.cpp
  evaluate.cpp
  bench_conv.cpp
  slot_probe.cpp
)
target_link_libraries(langground_policy
  PUBLIC langground_policy_core langground_trainer_models opencv_videoio
  PRIVATE langground_sim nlohmann_json::nlohmann_json)

# The phase-2 commands over the client SDK (linked into langground-train by trainer/CMakeLists.txt).
add_library(langground_policy_sdk STATIC
  sdk_env_batch.cpp
  train_policy.cpp
  cmd_train_policy.cpp
  cmd_eval.cpp
  cmd_report.cpp
  cmd_run.cpp
  cmd_bench_conv.cpp
  probe_run.cpp
  cmd_probe.cpp
  cmd_weight_instructions.cpp
)
target_link_libraries(langground_policy_sdk PUBLIC langground_policy langground_trainer_sdk
  PRIVATE nlohmann_json::nlohmann_json)
