# auvsim::dds — participant, QoS per topic, topic names, message conversion, sim clock.
add_library(auvsim_dds STATIC convert.cpp participant.cpp qos.cpp)
add_library(auvsim::dds ALIAS auvsim_dds)
auvsim_include_folders(auvsim_dds PUBLIC idl/bridge)
target_link_libraries(auvsim_dds PUBLIC auvsim::msgs auvsim::core auvsim::runtime fastrtps fastcdr Eigen3::Eigen
                                 PRIVATE spdlog::spdlog)
target_compile_definitions(auvsim_dds PUBLIC EIGEN_MPL2_ONLY)
auvsim_warnings(auvsim_dds)
