# websocketpp 0.8 does not compile as C++20 (template-ids on its constructors), so the one file
# that includes it is built as C++17 behind a header free of websocketpp types (websocket_server.h).
add_library(headmotion_live_websocket OBJECT websocket_server.cc)
set_target_properties(headmotion_live_websocket PROPERTIES CXX_STANDARD 17)
# asio's scheduler, inlined here at -O3, trips GCC's flow-based -Wnull-dereference inside the
# system header (the warning is issued after inlining, where -isystem no longer hides it).
target_compile_options(headmotion_live_websocket PRIVATE ${HEADMOTION_WARNINGS}
                       ${HEADMOTION_FUZZ_COVERAGE} -Wno-null-dereference)
target_compile_definitions(headmotion_live_websocket PRIVATE ASIO_STANDALONE)
target_include_directories(headmotion_live_websocket PRIVATE ${PROJECT_SOURCE_DIR}/include
                           ${PROJECT_SOURCE_DIR}/src)
target_include_directories(headmotion_live_websocket SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR}
                           ${ASIO_INCLUDE_DIR})
target_link_libraries(headmotion_live_websocket PRIVATE Threads::Threads)

headmotion_module(NAME live
  SOURCES url.cc pose.cc encode.cc udp_socket.cc senders.cc sender_set.cc player.cc
          $<TARGET_OBJECTS:headmotion_live_websocket>
  PUBLIC_DEPS headmotion::motion headmotion::core Eigen3::Eigen
  PRIVATE_DEPS ${OSCPACK_LIBRARY} Threads::Threads nlohmann_json::nlohmann_json
  PRECOMPILE <Eigen/Geometry> <nlohmann/json.hpp>)
target_include_directories(headmotion_live SYSTEM PRIVATE ${OSCPACK_INCLUDE_DIR})
