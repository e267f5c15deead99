# auvsim::topics — the topic names alone (bridge/topics.hpp, no DDS in it), also in a build
# without DDS: the security permissions that `auvsim security init` writes name the topics.
add_library(auvsim_topics INTERFACE)
add_library(auvsim::topics ALIAS auvsim_topics)
auvsim_include_folders(auvsim_topics INTERFACE idl/bridge/topics.hpp)
if(NOT AUVSIM_BUILD_DDS)
  return()
endif()

# auvsim::msgs — types generated from the IDL at build time (nothing generated is committed),
# and auvsim::dds — the small hand-written bridge around them (bridge/).
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(AUVSIM_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/auvsim_msgs.idl)
set(AUVSIM_MSGS_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)

set(AUVSIM_MSGS_SOURCES "")
set(AUVSIM_MSGS_HEADERS "")
foreach(idl IN LISTS AUVSIM_IDL_FILES)
  get_filename_component(stem ${idl} NAME_WE)
  set(outputs
    ${AUVSIM_MSGS_GEN_DIR}/${stem}.cxx ${AUVSIM_MSGS_GEN_DIR}/${stem}.h
    ${AUVSIM_MSGS_GEN_DIR}/${stem}PubSubTypes.cxx ${AUVSIM_MSGS_GEN_DIR}/${stem}PubSubTypes.h)
  # No -typeobject: nothing here needs XTypes type objects (no content filter; discovery leaves
  # the type information out for other vendors), and with them every generated constructor
  # re-registers all the types' objects (tens of microseconds a message). The output folder
  # must exist.
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AUVSIM_MSGS_GEN_DIR}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${AUVSIM_MSGS_GEN_DIR} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen ${stem}.idl"
    VERBATIM)
  list(APPEND AUVSIM_MSGS_SOURCES ${AUVSIM_MSGS_GEN_DIR}/${stem}.cxx
       ${AUVSIM_MSGS_GEN_DIR}/${stem}PubSubTypes.cxx)
endforeach()

# Generated code: no project warning flags (they are not our code); its headers are SYSTEM includes so
# that our own targets' warnings do not fire inside them.
add_library(auvsim_msgs STATIC ${AUVSIM_MSGS_SOURCES})
add_library(auvsim::msgs ALIAS auvsim_msgs)
target_include_directories(auvsim_msgs SYSTEM PUBLIC ${AUVSIM_MSGS_GEN_DIR})
target_link_libraries(auvsim_msgs PUBLIC fastrtps fastcdr)
set_target_properties(auvsim_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(bridge)
