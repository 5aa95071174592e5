# hololens-bridge/: the websocket endpoint for the companion app (rosbridge v2).

# protocol: message decoding, Unity -> REP-103, pairing and access (no networking).
add_library(holonav_bridge_protocol protocol/messages.cc protocol/pairing.cc protocol/rosapi.cc
  protocol/session.cc)
target_include_directories(holonav_bridge_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_bridge_protocol PUBLIC holonav_io holonav_geometry holonav_common
  nlohmann_json::nlohmann_json PRIVATE holonav_warnings)

# server: the websocket endpoint (Boost.Beast on Asio).
add_library(holonav_bridge_server server/server.cc)
target_include_directories(holonav_bridge_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_bridge_server PUBLIC holonav_bridge_protocol Boost::boost Threads::Threads
  OpenSSL::SSL PRIVATE holonav_warnings)

# companion-sim: the simulated HoloLens companion app (a real websocket client).
add_library(holonav_companion_sim companion-sim/companion_app.cc)
target_include_directories(holonav_companion_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_companion_sim PUBLIC holonav_bridge_protocol Boost::boost Threads::Threads
  PRIVATE holonav_warnings)
