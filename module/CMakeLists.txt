# module/: the HoloNav service's core libraries and tools. One target per concept folder.

# common: Result/Status and atomic file writes (no dependencies).
add_library(holonav_common common/atomic_file.cc common/secrets.cc)
target_include_directories(holonav_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_common PRIVATE holonav_warnings)

# Geometry: rigid transforms named by frames (no JSON, no middleware).
add_library(holonav_geometry geometry/mesh_patches.cc geometry/rigid_transform.cc)
target_include_directories(holonav_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_geometry PUBLIC Eigen3::Eigen PRIVATE holonav_warnings)

# calibration: the off-line head <-> device calibration (Eigen, Ceres; no JSON, no SDK).
add_library(holonav_calibration
  calibration/calibrate.cc
  calibration/hand_eye_streams.cc
  calibration/motion_pair.cc
  calibration/noise_estimate.cc
  calibration/observability.cc)
target_include_directories(holonav_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_calibration PUBLIC holonav_geometry holonav_common Ceres::ceres
  PRIVATE holonav_warnings)
if(HOLONAV_SANITIZE)
  # ./run sanitize checks the servers and the service; the Ceres solver code is its slowest
  # part to build instrumented and takes no network input: built plain there (tested in ./run test).
  target_compile_options(holonav_calibration PRIVATE -fno-sanitize=all)
endif()

# localization: the on-line foot localization (Eigen only; no JSON, no SDK).
add_library(holonav_localization
  localization/floor_correction.cc
  localization/localizer.cc
  localization/time_alignment.cc)
target_include_directories(holonav_localization PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_localization PUBLIC holonav_geometry holonav_common
  PRIVATE holonav_warnings)

# io: JSON and file formats (docs/formats.md), the adapter between files and the core types.
add_library(holonav_io
  io/calibration_json.cc
  io/calibration_log_json.cc
  io/json_fields.cc
  io/mesh_json.cc
  io/pose_json.cc
  io/stream_json.cc)
target_include_directories(holonav_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_io PUBLIC holonav_common holonav_geometry holonav_calibration nlohmann_json::nlohmann_json
  PRIVATE holonav_warnings)

# sdk: the robot's SDK boundary beyond the interfaces: Pepper's base sensors in ALMemory.
add_library(holonav_sdk sdk/base_sensors.cc)
target_include_directories(holonav_sdk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_sdk PUBLIC holonav_common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE holonav_warnings)

# sdk/sim: the simulated Pepper and HoloLens (the mocked SDK).
add_library(holonav_sim
  sdk/sim/sim_base_sensors.cc
  sdk/sim/site_obstacles.cc
  sdk/sim/pepper_kinematics.cc
  sdk/sim/scenario.cc
  sdk/sim/sim_hololens.cc
  sdk/sim/sim_memory.cc
  sdk/sim/sim_pepper.cc
  sdk/sim/sim_site.cc
  sdk/sim/live_sim.cc
  sdk/sim/sim_world.cc
  sdk/sim/spatial_mesh.cc)
target_include_directories(holonav_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_sim PUBLIC holonav_geometry holonav_io holonav_map holonav_behavior holonav_sdk
  nlohmann_json::nlohmann_json PRIVATE holonav_warnings)

# behavior: robot motion sequences over the SDK interface (calibration motions).
add_library(holonav_behavior behavior/calibration_motions.cc behavior/device_feed.cc)
target_include_directories(holonav_behavior PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_behavior PUBLIC holonav_geometry holonav_common
  PRIVATE holonav_localization holonav_warnings)

# tools: thin executables.
add_library(holonav_tools_args tools/args.cc)
target_include_directories(holonav_tools_args PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_tools_args PUBLIC holonav_common PRIVATE holonav_warnings)

add_executable(holonav-sim tools/holonav_sim.cc)
target_link_libraries(holonav-sim PRIVATE holonav_sim holonav_io holonav_tools_args holonav_warnings)

add_executable(holonav-calib tools/holonav_calib.cc)
target_link_libraries(holonav-calib PRIVATE holonav_calibration holonav_io holonav_tools_args
  holonav_warnings)

add_executable(holonav-localize tools/holonav_localize.cc)
target_link_libraries(holonav-localize PRIVATE holonav_localization holonav_io holonav_tools_args
  holonav_warnings)

# The floor-map tools (nav/'s libraries; the JSON and files are the tools' own).
add_executable(holonav-plan tools/holonav_plan.cc)
target_link_libraries(holonav-plan PRIVATE holonav_planning holonav_tools_args
  nlohmann_json::nlohmann_json holonav_warnings)
add_executable(holonav-align tools/holonav_align.cc)
target_link_libraries(holonav-align PRIVATE holonav_alignment holonav_io holonav_tools_args
  holonav_warnings)
add_executable(holonav-map tools/holonav_map.cc)
target_link_libraries(holonav-map PRIVATE holonav_alignment holonav_io holonav_tools_args
  holonav_warnings)

# service: the HoloNav service (state machine, calibration behavior, localization, alignment,
# navigation) over the SDK interface; config file and status JSON.
add_library(holonav_service
  service/anchor_keeper.cc
  service/calibration_job.cc
  service/holonav_service.cc
  service/navigator.cc
  service/service_config.cc
  service/service_options.cc
  service/status_json.cc)
target_include_directories(holonav_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_service PUBLIC holonav_behavior holonav_calibration holonav_localization
  holonav_io holonav_costmap holonav_planning holonav_dwa holonav_alignment holonav_map holonav_sdk
  nlohmann_json::nlohmann_json PRIVATE holonav_warnings)

# The service on the simulated Pepper (tests, `holonav --sim`, the demo).
add_library(holonav_sim_service service/sim_service.cc)
target_link_libraries(holonav_sim_service PUBLIC holonav_service holonav_sim PRIVATE holonav_warnings)

# The whole system on a PC: the service on the simulated Pepper, the bridge, the simulated
# companion app (holonav --sim, tests, the headless demo).
# http: the web page's API and HTTP server (Beast).
add_library(holonav_http http/api.cc http/http_server.cc http/operator_access.cc)
target_include_directories(holonav_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_http PUBLIC holonav_service Boost::boost Threads::Threads
  opencv_imgcodecs opencv_imgproc opencv_objdetect PRIVATE holonav_warnings)

add_library(holonav_service_host tools/service_host.cc)
target_include_directories(holonav_service_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_service_host PUBLIC holonav_service holonav_bridge_server holonav_http
  PRIVATE holonav_warnings)

add_library(holonav_sim_system tools/sim_system.cc tools/sim_companion.cc)
target_include_directories(holonav_sim_system PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_sim_system PUBLIC holonav_sim_service holonav_service_host
  holonav_companion_sim PRIVATE holonav_warnings)

# sdk/naoqi: the libqi adapter (the robot's SDK), with -DHOLONAV_WITH_NAOQI=ON (./run's
# default): libqi is built from source once per machine (sdk/naoqi/libqi/libqi.cmake).
if(HOLONAV_WITH_NAOQI)
  include(sdk/naoqi/libqi/libqi.cmake)
  set(HOLONAV_NAOQI_SOURCES sdk/naoqi/naoqi_robot.cc sdk/naoqi/holonav_qi.cc sdk/naoqi/robot_mode.cc)
  add_library(holonav_naoqi ${HOLONAV_NAOQI_SOURCES})
  target_include_directories(holonav_naoqi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(holonav_naoqi PUBLIC holonav_behavior holonav_service holonav_service_host
    qi::qi nlohmann_json::nlohmann_json PRIVATE holonav_warnings)
  # qi's headers: GNU extensions (its log macros) and the Boost 1.74 shim, for every user.
  target_compile_options(holonav_naoqi PUBLIC "SHELL:-include ${HOLONAV_QI_SHIM}")
  set_target_properties(holonav_naoqi PROPERTIES CXX_EXTENSIONS ON)
  # The fake NAOqi services (tests, holonav-fake-naoqi).
  add_library(holonav_fake_naoqi sdk/naoqi/fake_naoqi.cc)
  target_link_libraries(holonav_fake_naoqi PUBLIC holonav_naoqi PRIVATE holonav_warnings)
  set_target_properties(holonav_fake_naoqi PROPERTIES CXX_EXTENSIONS ON)
  # The same sources against libqi 2.5.7.1's headers (NAOqi 2.5, Pepper's API level), syntax
  # only: what works with libqi 4 alone fails the build here.
  add_library(holonav_naoqi_api25 OBJECT ${HOLONAV_NAOQI_SOURCES} sdk/naoqi/fake_naoqi.cc)
  target_include_directories(holonav_naoqi_api25 SYSTEM BEFORE PRIVATE ${HOLONAV_LIBQI_25_CONFIG}
    ${HOLONAV_LIBQI_25_HEADERS} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(holonav_naoqi_api25 PRIVATE holonav_behavior holonav_service
    holonav_service_host Boost::boost nlohmann_json::nlohmann_json holonav_warnings)
  # (libqi 2.5's headers were written against an older Boost whose headers pulled in
  # boost/type_traits.hpp along the way; 1.74's do not.)
  target_compile_options(holonav_naoqi_api25 PRIVATE -fsyntax-only
    "SHELL:-include ${HOLONAV_QI_SHIM}" "SHELL:-include boost/type_traits.hpp")
  set_target_properties(holonav_naoqi_api25 PROPERTIES CXX_EXTENSIONS ON CXX_COMPILER_LAUNCHER "")
endif()

# holonav: the service executable. `holonav --sim` (the whole system in simulation) always;
# `holonav --robot tcp://HOST:9559` (on a robot's NAOqi) with -DHOLONAV_WITH_NAOQI=ON.
add_executable(holonav tools/holonav_main.cc)
target_link_libraries(holonav PRIVATE holonav_sim_system holonav_tools_args holonav_warnings)
if(HOLONAV_WITH_NAOQI)
  target_link_libraries(holonav PRIVATE holonav_naoqi)
  target_compile_definitions(holonav PRIVATE HOLONAV_WITH_NAOQI=1)
  set_target_properties(holonav PROPERTIES CXX_EXTENSIONS ON)
  # holonav-fake-naoqi: fake ALMotion / ALMemory / ALTabletService over the live simulated
  # Pepper, in a qi session: what `holonav --robot` is tested against.
  add_executable(holonav-fake-naoqi tools/holonav_fake_naoqi.cc)
  target_link_libraries(holonav-fake-naoqi PRIVATE holonav_fake_naoqi holonav_sim_system
    holonav_tools_args holonav_warnings)
  set_target_properties(holonav-fake-naoqi PROPERTIES CXX_EXTENSIONS ON)
  target_compile_definitions(holonav-fake-naoqi PRIVATE
    HOLONAV_DEFAULT_MAP="${HOLONAV_SHARED_DATA}/maps/willow-2010-02-18-0.10.yaml")
endif()
add_executable(holonav-demo tools/holonav_demo.cc)
target_link_libraries(holonav-demo PRIVATE holonav_sim_system holonav_tools_args holonav_warnings)
foreach(tool holonav holonav-demo)
  target_compile_definitions(${tool} PRIVATE
    HOLONAV_DEFAULT_MAP="${HOLONAV_SHARED_DATA}/maps/willow-2010-02-18-0.10.yaml"
    HOLONAV_WEB_ROOT="${CMAKE_SOURCE_DIR}/web")
endforeach()
