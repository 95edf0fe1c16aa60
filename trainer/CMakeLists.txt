# Torch-free parts (fast to compile): dataset, collector, flag parsing, loss curve.
add_library(langground_trainer_core STATIC
  dataset.cpp
  collector.cpp
  cli_args.cpp
  loss_curve.cpp
  interrupt.cpp
  output_dir.cpp
)
target_include_directories(langground_trainer_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(langground_trainer_core
  PUBLIC ${OpenCV_LIBS} langground_sim
  PRIVATE nlohmann_json::nlohmann_json)

# Reaching envs: every frame the trainer sees comes through the client SDK (embedded or remote).
add_library(langground_trainer_sdk STATIC
  connection.cpp
  sdk_frame_source.cpp
)
target_link_libraries(langground_trainer_sdk PUBLIC langground_trainer_core langground_client)

# LibTorch parts: models, attention, checkpoints, training, encoding, figures, benchmark.
# Each of these translation units costs ~15 s to compile; keep them few.
add_library(langground_trainer_models STATIC
  filterbank.cpp
  step_linear.cpp
  dense_gemm.cpp
  draw_pointwise.cpp
  draw_model.cpp
  vae_model.cpp
  checkpoint.cpp
  torch_runtime.cpp
  train_draw.cpp
  encoder.cpp
  figures.cpp
  bench_draw.cpp
)
target_link_libraries(langground_trainer_models
  PUBLIC langground_trainer_core ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS}
  PRIVATE nlohmann_json::nlohmann_json ${LANGGROUND_DNNL_LIBRARY})
target_include_directories(langground_trainer_models PRIVATE ${LANGGROUND_DNNL_INCLUDE_DIR})

add_subdirectory(policy)

add_executable(langground-train
  main.cpp
  cmd_collect.cpp
  cmd_train_draw.cpp
  cmd_encode.cpp
  cmd_figures.cpp
  cmd_bench_draw.cpp
)
target_link_libraries(langground-train PRIVATE langground_trainer_models langground_trainer_sdk
  langground_policy_sdk)
