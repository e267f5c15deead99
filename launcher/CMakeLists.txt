# auvsim::launcher — what starts a distributed run (`auvsim run`, the distributed soak): the
# processes of a run and their process group, the domain locks, the capacity check, the hosts
# file, the security files, the start-up and stop, the truth and summary of the run directory;
# and the helpers the front end shares with it (programs.hpp). A library of its own, so the
# tests link it instead of compiling its files into themselves.
# The participant keys of the run's certificates: OpenSSL's headers here, libcrypto loaded at
# run time (run_security.cpp), so that the in-process commands do not load it.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(auvsim_launcher STATIC process_group.cpp programs.cpp run_capacity.cpp run_domain.cpp
            run_hosts.cpp run_launcher.cpp run_security.cpp run_startup.cpp run_summary.cpp
            run_supervise.cpp run_truth.cpp)
add_library(auvsim::launcher ALIAS auvsim_launcher)
auvsim_include_folders(auvsim_launcher PUBLIC launcher)
target_link_libraries(auvsim_launcher PUBLIC auvsim::core auvsim::runtime auvsim::recording
                      auvsim::topics PRIVATE yaml-cpp nlohmann_json::nlohmann_json fmt::fmt ${CMAKE_DL_LIBS})
target_include_directories(auvsim_launcher PRIVATE ${OPENSSL_INCLUDE_DIR})
auvsim_warnings(auvsim_launcher)
