# HoloNav: indoor navigation for Pepper with a HoloLens on its head.
# One library target per concept folder; executables are thin. See README.md.
cmake_minimum_required(VERSION 3.18)
project(holonav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HOLONAV_WERROR "Treat compiler warnings as errors (CI)" ON)
option(HOLONAV_BUILD_TESTS "Build unit tests" ON)
option(HOLONAV_BUILD_BENCHMARKS "Build benchmarks" ON)
option(HOLONAV_WITH_NAOQI "Build the libqi adapter and holonav --robot (builds libqi from source, once per machine)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Dependencies: all from Debian 12 packages (see ./run for the package names).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(ompl REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d objdetect)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # the bridge's optional wss://
if(HOLONAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(HOLONAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ./run sanitize: AddressSanitizer + UndefinedBehaviorSanitizer on everything HoloNav compiles
# (the Debian libraries it links stay uninstrumented); any report ends the process with an error.
option(HOLONAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(HOLONAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# ThreadSanitizer (it cannot be combined with AddressSanitizer): ./run sanitize builds the
# planner's thread and the navigator that calls it with it.
option(HOLONAV_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
if(HOLONAV_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Warnings for our own code only (dependencies come in as SYSTEM includes).
add_library(holonav_warnings INTERFACE)
target_compile_options(holonav_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(HOLONAV_WERROR)
  target_compile_options(holonav_warnings INTERFACE -Werror)
endif()

# The shared data (floor maps, MovingAI, hand-eye datasets): tests, benchmarks and the demo's map.
set(HOLONAV_SHARED_DATA "${CMAKE_SOURCE_DIR}/tests/data" CACHE PATH
    "The shared data folder (floor maps, MovingAI, hand-eye datasets)")

add_subdirectory(module)
add_subdirectory(nav)
add_subdirectory(hololens-bridge)

if(HOLONAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # The HoloLens 2 app's core in C# with its tests (Mono here; Unity on the device).
  add_subdirectory(hololens-bridge/companion-app)
endif()
