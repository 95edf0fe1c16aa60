# Phase 2: grounding policies, A3C, evaluation. Torch-free pieces in their own small library.
add_library(langground_policy_core STATIC
  vocabulary.cpp
  gae.cpp
  scripted_agent.cpp
)
target_include_directories(langground_policy_core PUBLIC ${PROJECT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/client_sdk/include)

# LibTorch parts (each TU ~15 s to compile).
add_library(langground_policy STATIC
  policy_net.cpp
  observation.cpp
  a3c.cpp
  evaluate.cpp
)
target_link_libraries(langground_policy
  PUBLIC langground_policy_core langground_trainer_models ${OpenCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
target_link_libraries(langground_policy PUBLIC opencv_videoio)

# The SDK adapter, when the client SDK is built.
if(TARGET langground_client)
  add_library(langground_policy_sdk STATIC sdk_env_batch.cpp)
  target_link_libraries(langground_policy_sdk PUBLIC langground_policy langground_client)
endif()
