# Tests: unit and integration tests on the mocked SDK (ctest runs them all: ./run test).
include(GoogleTest)


# holonav_test(name [SERIAL] sources...): SERIAL runs its tests alone (timing-sensitive ones).
function(holonav_test name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "SERIAL" "" "")
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE GTest::gtest_main holonav_warnings)
  target_compile_definitions(${name} PRIVATE
    HOLONAV_SHARED_DATA="${HOLONAV_SHARED_DATA}"
    HOLONAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HOLONAV_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  # Each test carries its executable's name as a label (./run sanitize selects by it).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RUN_SERIAL ${serial}
                       LABELS ${name})
endfunction()

holonav_test(geometry_test unit/geometry_test.cc)
target_link_libraries(geometry_test PRIVATE holonav_geometry)

holonav_test(io_test unit/io_test.cc)
target_link_libraries(io_test PRIVATE holonav_io)

holonav_test(map_io_test unit/map_io_test.cc)
target_link_libraries(map_io_test PRIVATE holonav_map)

holonav_test(sim_test unit/sim_pepper_test.cc unit/sim_hololens_test.cc unit/sim_world_test.cc)
target_link_libraries(sim_test PRIVATE holonav_sim holonav_io)

holonav_test(tools_test unit/tools_test.cc)
target_link_libraries(tools_test PRIVATE holonav_io)
add_dependencies(tools_test holonav-sim holonav-calib holonav-localize holonav-plan holonav-align holonav)

if(HOLONAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The hand-eye datasets are zips in tests/data; unpack them into the build tree (CMake does it
# itself: no unzip needed).
set(HOLONAV_HANDEYE_DIR "${CMAKE_BINARY_DIR}/data/handeye")
file(GLOB _handeye_zips "${HOLONAV_SHARED_DATA}/handeye/*.zip")
foreach(_zip ${_handeye_zips})
  get_filename_component(_name ${_zip} NAME_WE)
  if(NOT EXISTS "${HOLONAV_HANDEYE_DIR}/${_name}")
    file(ARCHIVE_EXTRACT INPUT ${_zip} DESTINATION "${HOLONAV_HANDEYE_DIR}/${_name}")
  endif()
endforeach()

holonav_test(calibration_test unit/calibration_test.cc)
target_link_libraries(calibration_test PRIVATE holonav_calibration holonav_sim holonav_behavior
  holonav_test_support)

holonav_test(localization_test unit/localization_test.cc)
target_link_libraries(localization_test PRIVATE holonav_localization holonav_sim holonav_test_support)

holonav_test(nav_test unit/nav_test.cc)
target_link_libraries(nav_test PRIVATE holonav_planning holonav_dwa holonav_sim)

holonav_test(alignment_test unit/alignment_test.cc)
target_link_libraries(alignment_test PRIVATE holonav_alignment holonav_sim)

# The willow drive with drift and re-anchoring (a test and a benchmark share it).
add_library(holonav_test_support support/willow_drive.cc support/shake_stream.cc
  support/hand_eye_log.cc)
target_include_directories(holonav_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(holonav_test_support PUBLIC holonav_alignment holonav_planning holonav_dwa holonav_localization
  holonav_sim holonav_behavior holonav_calibration PRIVATE holonav_warnings)

holonav_test(reanchoring_test unit/reanchoring_test.cc)
target_link_libraries(reanchoring_test PRIVATE holonav_test_support)

holonav_test(bridge_protocol_test unit/bridge_protocol_test.cc)
target_link_libraries(bridge_protocol_test PRIVATE holonav_bridge_protocol)

holonav_test(bridge_server_test unit/bridge_server_test.cc)
target_link_libraries(bridge_server_test PRIVATE holonav_bridge_server)

# Fuzzing (clang + libFuzzer): configure with -DHOLONAV_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++.
option(HOLONAV_FUZZ "Build the libFuzzer targets" OFF)
if(HOLONAV_FUZZ)
  add_executable(holonav-fuzz-session fuzz/session_fuzz.cc)
  target_compile_options(holonav-fuzz-session PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(holonav-fuzz-session PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(holonav-fuzz-session PRIVATE holonav_bridge_protocol)
endif()

holonav_test(companion_sim_test unit/companion_sim_test.cc)
target_link_libraries(companion_sim_test PRIVATE holonav_bridge_server holonav_companion_sim holonav_sim)

# A real third-party client: the npm package ws (roslibjs' websocket client) against
# `holonav --sim` (tests/node; ./run test installs it with npm ci).
find_program(HOLONAV_NODE node)
if(HOLONAV_NODE)
  add_test(NAME node_ws_bridge COMMAND ${HOLONAV_NODE} --test bridge.test.mjs
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/node)
  set_tests_properties(node_ws_bridge PROPERTIES ENVIRONMENT "HOLONAV_BIN=$<TARGET_FILE:holonav>" TIMEOUT 120
                       LABELS node_ws_bridge)
  # The stock npm roslib client, left at its defaults (tests/node/roslib.test.mjs).
  add_test(NAME node_roslib_bridge COMMAND ${HOLONAV_NODE} --test roslib.test.mjs
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/node)
  set_tests_properties(node_roslib_bridge PROPERTIES ENVIRONMENT "HOLONAV_BIN=$<TARGET_FILE:holonav>"
                       TIMEOUT 120 LABELS node_roslib_bridge)
  # The web page in Debian's Chromium (playwright-core); screenshots into build/artifacts/web.
  # Timing-sensitive (the simulated robot runs at 10x the wall clock): run alone.
  add_test(NAME web_browser COMMAND ${HOLONAV_NODE} --test web.test.mjs
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/node)
  set_tests_properties(web_browser PROPERTIES RUN_SERIAL TRUE TIMEOUT 300 ENVIRONMENT
    "HOLONAV_BIN=$<TARGET_FILE:holonav>;HOLONAV_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/web;CHROMIUM=/usr/bin/chromium")
else()
  message(WARNING "node not found: the Node client tests are not registered")
endif()

holonav_test(service_test unit/service_test.cc)
target_link_libraries(service_test PRIVATE holonav_sim_service)

# Obstacles the map does not have: the live layer, the base sensors, waiting and blocked goals.
holonav_test(obstacles_test unit/obstacles_test.cc)
target_link_libraries(obstacles_test PRIVATE holonav_service holonav_sim)

# The service's parts on their own: the calibration job, the anchor keeper, the navigator.
holonav_test(service_parts_test unit/service_parts_test.cc)
target_link_libraries(service_parts_test PRIVATE holonav_service holonav_sim)

# The whole system over real sockets in real time (bridge + service + simulated app).
# Timing-sensitive (a 200 ms bound on a shared machine): run alone.
holonav_test(system_test SERIAL unit/system_test.cc)
target_link_libraries(system_test PRIVATE holonav_sim_system)

# The Pepper package: manifest, behaviors, box scripts, the adapter's registration, the .pkg.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME package_layout COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.py
           ${CMAKE_SOURCE_DIR} $<TARGET_FILE:holonav> ${HOLONAV_SHARED_DATA})
  add_test(NAME package_boxes_python3 COMMAND ${Python3_EXECUTABLE}
           ${CMAKE_CURRENT_SOURCE_DIR}/package/compile_boxes.py ${CMAKE_SOURCE_DIR})
else()
  message(WARNING "python3 not found: the package test is not registered")
endif()
# The boxes under Python 2.7, NAOqi 2.5's: Debian 12 has none, these machines' image carries
# one under pyenv. Where there is none the test reports itself skipped (exit 77), not passed.
file(GLOB HOLONAV_PYENV_27 "$ENV{HOME}/.pyenv/versions/2.7*/bin")
find_program(HOLONAV_PYTHON27 NAMES python2.7 HINTS ${HOLONAV_PYENV_27} NO_CACHE)
if(HOLONAV_PYTHON27)
  add_test(NAME package_boxes_python27 COMMAND ${HOLONAV_PYTHON27}
           ${CMAKE_CURRENT_SOURCE_DIR}/package/compile_boxes.py ${CMAKE_SOURCE_DIR})
else()
  add_test(NAME package_boxes_python27 COMMAND sh -c
           "echo 'no Python 2.7 on this machine (pyenv versions): the boxes are not checked with it'; exit 77")
endif()
set_tests_properties(package_boxes_python27 PROPERTIES SKIP_RETURN_CODE 77)
# The package with its libraries bundled runs with every system library but glibc's hidden
# (a private mount namespace: root only; elsewhere it reports itself skipped).
add_test(NAME package_bundle_runs_without_system_libraries COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/package/bundle_test.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:holonav>
         ${HOLONAV_SHARED_DATA}/maps/willow-2010-02-18-0.10.yaml ${CMAKE_BINARY_DIR}/test-tmp/bundle)
set_tests_properties(package_bundle_runs_without_system_libraries PROPERTIES SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)
# ... and with glibc bundled too (what the robot's i686 package does, module/tools/robot_build.sh):
# the package's own loader resolves every library, libc's included, from its lib/.
add_test(NAME package_bundle_with_glibc_runs_on_its_own_loader COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/package/bundle_test.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:holonav>
         ${HOLONAV_SHARED_DATA}/maps/willow-2010-02-18-0.10.yaml ${CMAKE_BINARY_DIR}/test-tmp/bundle-glibc
         --bundle-glibc)
set_tests_properties(package_bundle_with_glibc_runs_on_its_own_loader PROPERTIES SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)

# The headless demo (the paper's Fig. 7 as a script through the web API); fails unless every
# target is met. Its report goes to build/artifacts/demo-report.json. Timing-sensitive: alone.
add_test(NAME demo_headless COMMAND $<TARGET_FILE:holonav-demo> --report ${CMAKE_BINARY_DIR}/artifacts/demo-report.json
         --state-dir ${CMAKE_BINARY_DIR}/test-tmp/demo)
set_tests_properties(demo_headless PROPERTIES RUN_SERIAL TRUE TIMEOUT 600)
# The same with four people crossing the route and two boxes the map does not have (issue 17):
# the robot must reach the room without touching anything. At half the demo's speed, so that a
# loaded CI machine leaves the wall-clock parts (the websocket, the servers) room.
add_test(NAME demo_obstacles COMMAND $<TARGET_FILE:holonav-demo> --obstacles 4 --seed 5 --speed 5
         --report ${CMAKE_BINARY_DIR}/artifacts/demo-obstacles-report.json
         --state-dir ${CMAKE_BINARY_DIR}/test-tmp/demo-obstacles)
set_tests_properties(demo_obstacles PROPERTIES RUN_SERIAL TRUE TIMEOUT 600)
# Bad arguments end it before anything runs, with the usage and what was wrong.
add_test(NAME demo_bad_trace_period COMMAND $<TARGET_FILE:holonav-demo> --trace-period 0.01)
set_tests_properties(demo_bad_trace_period PROPERTIES
  PASS_REGULAR_EXPRESSION "--trace-period must be in \\[0.1, 10\\]")

holonav_test(http_test unit/http_test.cc)
target_link_libraries(http_test PRIVATE holonav_http holonav_sim_service)

# The libqi adapter against fake NAOqi services in real qi sessions (-DHOLONAV_WITH_NAOQI=ON;
# ./run's default). ctest names start with "naoqi.".
if(NOT HOLONAV_WITH_NAOQI)
  add_test(NAME naoqi_not_built COMMAND sh -c
           "echo 'built without the NAOqi adapter (-DHOLONAV_WITH_NAOQI=OFF): its tests did not run'; exit 77")
  set_tests_properties(naoqi_not_built PROPERTIES SKIP_RETURN_CODE 77)
endif()
if(HOLONAV_WITH_NAOQI)
  add_executable(naoqi_adapter_test naoqi/naoqi_adapter_test.cc)
  target_link_libraries(naoqi_adapter_test PRIVATE GTest::gtest_main holonav_fake_naoqi
    holonav_naoqi holonav_sim_service holonav_warnings)
  set_target_properties(naoqi_adapter_test PROPERTIES CXX_EXTENSIONS ON)
  target_compile_definitions(naoqi_adapter_test PRIVATE HOLONAV_SHARED_DATA="${HOLONAV_SHARED_DATA}"
    HOLONAV_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(naoqi_adapter_test TEST_PREFIX "naoqi." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS naoqi_adapter_test)
endif()
if(HOLONAV_WITH_NAOQI AND Python3_FOUND)
  # holonav --robot against holonav-fake-naoqi: calibration and a navigation leg over a real qi
  # session, then NAOqi killed and started again. Real time (a few minutes): alone.
  add_test(NAME naoqi_remote_robot COMMAND ${Python3_EXECUTABLE}
           ${CMAKE_CURRENT_SOURCE_DIR}/naoqi/remote_test.py ${CMAKE_BINARY_DIR}
           ${CMAKE_BINARY_DIR}/test-tmp/naoqi_remote --report ${CMAKE_BINARY_DIR}/artifacts/naoqi-remote-report.json)
  set_tests_properties(naoqi_remote_robot PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()
