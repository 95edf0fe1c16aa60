add_library(langground_sim STATIC
  scenario.cpp
  scenario_json.cpp
  kinematics.cpp
  env.cpp
  distractors.cpp
  scenario_validate.cpp
  scenario_store.cpp
  atomic_file.cpp
)
target_include_directories(langground_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(langground_sim PRIVATE LANGGROUND_DATA_DIR="${LANGGROUND_DATA_DIR}")
target_link_libraries(langground_sim PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(langground_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
