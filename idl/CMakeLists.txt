# Type support for idl/langground.idl, generated at build time by fastddsgen (it must match the
# installed Fast DDS, so it is never committed). -cs: member names may differ from type names only
# by case. No -typeobject: the generated constructors would then register the type objects on
# every construction (slow, and racy across threads), and nothing here needs them: the
# content filters read ids from the serialized sample (server/service/id_filter.h).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen/idl)
file(MAKE_DIRECTORY ${gen_dir})
set(idl_file ${CMAKE_CURRENT_SOURCE_DIR}/langground.idl)
set(gen_sources ${gen_dir}/langground.cxx ${gen_dir}/langgroundPubSubTypes.cxx)
set(gen_headers ${gen_dir}/langground.h ${gen_dir}/langgroundPubSubTypes.h)
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -d ${gen_dir} ${idl_file}
  DEPENDS ${idl_file}
  COMMENT "fastddsgen langground.idl"
  VERBATIM)

add_library(langground_idl STATIC ${gen_sources})
# Consumers include "idl/langground.h"; the generated files include each other by bare name.
target_include_directories(langground_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen ${gen_dir})
target_link_libraries(langground_idl PUBLIC fastrtps fastcdr)
set_target_properties(langground_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code: keep the project's warning flags from failing on it.
target_compile_options(langground_idl PRIVATE -Wno-unused-parameter -Wno-unused-variable)
