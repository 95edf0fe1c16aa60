# Benchmarks: executables that print numbers (not ctest tests; timing asserts would flake).
if(TARGET langground_render)
  add_executable(langground-bench-sim bench_sim.cpp)
  target_link_libraries(langground-bench-sim PRIVATE langground_render langground_sim Threads::Threads)
endif()
# The DDS benchmark (client SDK against a server), when the SDK is built.
if(TARGET langground_client AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_dds.cpp)
  add_executable(langground-bench-dds bench_dds.cpp)
  target_link_libraries(langground-bench-dds PRIVATE langground_client langground_sim langground_render Threads::Threads)
  add_dependencies(langground-bench-dds langground-server)  # it starts the server binary beside it
endif()
