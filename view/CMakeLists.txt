# auvsim::view — the live view of a run and the replay of a recording: one server (the page over
# HTTP and the Foxglove WebSocket protocol on the same port), the feed that turns what the
# monitor records into the channels' messages, and the page itself (view/page/, copied to
# share/auvsim/view). No DDS: the formation monitor links it for `auvsim run --view`, the
# front end for `auvsim view RUN_DIR`.
find_package(websocketpp REQUIRED CONFIG)  # Debian: libwebsocketpp-dev, with libasio-dev
find_package(Threads REQUIRED)

# The WebSocket server alone, as C++17: websocketpp 0.8.2 does not compile as C++20 (its
# constructors are spelled with template-ids). Its header is standard-library only.
add_library(auvsim_view_server STATIC server.cpp)
set_target_properties(auvsim_view_server PROPERTIES CXX_STANDARD 17)
target_compile_definitions(auvsim_view_server PRIVATE ASIO_STANDALONE)
target_link_libraries(auvsim_view_server PUBLIC spdlog::spdlog
                      PRIVATE websocketpp::websocketpp nlohmann_json::nlohmann_json Threads::Threads)
auvsim_include_folders(auvsim_view_server PUBLIC view/server.hpp view/protocol.hpp)
auvsim_warnings(auvsim_view_server)

add_library(auvsim_view STATIC channels.cpp feed.cpp live.cpp replay.cpp)
add_library(auvsim::view ALIAS auvsim_view)
auvsim_include_folders(auvsim_view PUBLIC view)
target_link_libraries(auvsim_view PUBLIC auvsim_view_server auvsim::core auvsim::runtime
                      PRIVATE auvsim::recording nlohmann_json::nlohmann_json)
auvsim_warnings(auvsim_view)

# The page: build/share/auvsim/view/, where the monitor and `auvsim view` find it.
file(GLOB AUVSIM_VIEW_PAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
add_custom_target(auvsim_view_page ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share/auvsim/view
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${AUVSIM_VIEW_PAGE}
          ${CMAKE_BINARY_DIR}/share/auvsim/view/
  DEPENDS ${AUVSIM_VIEW_PAGE}
  COMMENT "Copying the view's page to share/auvsim/view")
add_dependencies(auvsim_view auvsim_view_page)
