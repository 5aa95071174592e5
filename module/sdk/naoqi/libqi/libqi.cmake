# libqi, NAOqi's messaging library (BSD-3), for -DHOLONAV_WITH_NAOQI=ON.
#
# Built from source once per machine into a cache outside the build tree, at configure time,
# then found with find_package(qi) from there: a second build tree, or `./run test` on a warm
# machine, takes it from the cache. The cache entry's name holds a key over everything that
# changes the binary: the source's SHA-256 (or the pinned commit), the Boost shim below, the
# build options, the compiler and its version, and Boost's version. An entry is complete only with its stamp file
# (written last); an incomplete one (a build killed half-way) is removed and built again.
#
# One Boost in one process: libqi links Boost's shared libraries (thread, chrono, filesystem,
# ...), HoloNav uses Boost's headers (Asio, Beast) and OMPL links Boost too. All of them must be
# the same Boost, or two copies of boost::asio / boost::thread state end up in one process
# (ODR violations that crash, not fail to link). So libqi is built against the very Boost this
# project found (Boost_DIR is handed down), its qi-config.cmake asks for that exact version,
# and the check below refuses a cache entry built against another. Debian 12's Boost is 1.74:
# libqi 4.0.5 needs one adjustment for it, force-included when libqi and its users compile
# (boost_std_placeholders.h). qi's headers also need GNU extensions (gnu++17) where included.
#
# Variables:
#   HOLONAV_LIBQI_SOURCE  a libqi source tarball or unpacked folder; default: the one in
#                         ../shared/third_party when present, else the upstream repository at
#                         the pinned commit (git checks the commit's hash)
#   HOLONAV_LIBQI_CACHE   the cache folder (default: $XDG_CACHE_HOME/holonav or ~/.cache/holonav)
#   HOLONAV_LIBQI_JOBS    parallel jobs for its build (default: the machine's cores)
# Defines: the imported target qi::qi, HOLONAV_QI_SHIM (the file to force-include) and
# HOLONAV_LIBQI_25_HEADERS (libqi 2.5.7.1's headers, Pepper's API level, for a syntax check).

include(FetchContent)

set(HOLONAV_LIBQI_VERSION 4.0.5)
set(HOLONAV_LIBQI_COMMIT 11849972c73ed6665d126a806acf03ed0c117179)  # tag qi-framework-v4.0.5
set(HOLONAV_LIBQI_SHA256 6b9eaab6d9e36f7ec4445a6b99fb187ff14cb7e6a644321ee8324e39ca794bee)
set(HOLONAV_LIBQI_25_COMMIT 5097934386e8a5b6d9b6c579b7dead99a1e1d550)  # tag v2.5.7.1
set(HOLONAV_LIBQI_25_SHA256 d9a39232e3e05f6384e914f09500330597d8a5934e7f4b10f836f7635aa229a6)
set(HOLONAV_LIBQI_REPOSITORY https://github.com/aldebaran/libqi.git)
set(_third_party "${CMAKE_SOURCE_DIR}/../shared/third_party")

set(_default_source "git")
if(EXISTS "${_third_party}/libqi-${HOLONAV_LIBQI_VERSION}.tar.gz")
  set(_default_source "${_third_party}/libqi-${HOLONAV_LIBQI_VERSION}.tar.gz")
endif()
set(HOLONAV_LIBQI_SOURCE "${_default_source}" CACHE STRING
    "libqi ${HOLONAV_LIBQI_VERSION}: a source tarball, an unpacked folder, or git (the pinned commit)")
if(DEFINED ENV{XDG_CACHE_HOME} AND NOT "$ENV{XDG_CACHE_HOME}" STREQUAL "")
  set(_default_cache "$ENV{XDG_CACHE_HOME}/holonav")
else()
  set(_default_cache "$ENV{HOME}/.cache/holonav")
endif()
set(HOLONAV_LIBQI_CACHE "${_default_cache}" CACHE PATH "Where built libqi versions are kept")
cmake_host_system_information(RESULT _cores QUERY NUMBER_OF_LOGICAL_CORES)
set(HOLONAV_LIBQI_JOBS "${_cores}" CACHE STRING "Parallel jobs for building libqi")

set(HOLONAV_QI_SHIM "${CMAKE_CURRENT_LIST_DIR}/boost_std_placeholders.h")

# The source: what it is, and its part of the key.
if(HOLONAV_LIBQI_SOURCE STREQUAL "git")
  set(_source_key "git-${HOLONAV_LIBQI_COMMIT}")
elseif(IS_DIRECTORY "${HOLONAV_LIBQI_SOURCE}")
  if(NOT EXISTS "${HOLONAV_LIBQI_SOURCE}/project.json")
    message(FATAL_ERROR "HOLONAV_LIBQI_SOURCE=${HOLONAV_LIBQI_SOURCE} is not a libqi source folder "
                        "(no project.json)")
  endif()
  file(READ "${HOLONAV_LIBQI_SOURCE}/project.json" _project_json)
  string(SHA256 _source_key "${HOLONAV_LIBQI_SOURCE}:${_project_json}")
elseif(EXISTS "${HOLONAV_LIBQI_SOURCE}")
  file(SHA256 "${HOLONAV_LIBQI_SOURCE}" _source_key)
  if(HOLONAV_LIBQI_SOURCE MATCHES "libqi-${HOLONAV_LIBQI_VERSION}\\.tar\\.gz$"
     AND NOT _source_key STREQUAL HOLONAV_LIBQI_SHA256)
    message(FATAL_ERROR "${HOLONAV_LIBQI_SOURCE}: SHA-256 ${_source_key}, expected "
                        "${HOLONAV_LIBQI_SHA256} (../shared/third_party/README.md)")
  endif()
else()
  message(FATAL_ERROR "HOLONAV_LIBQI_SOURCE=${HOLONAV_LIBQI_SOURCE}: no such file or folder "
                      "(a libqi tarball, an unpacked folder, or git)")
endif()
file(SHA256 "${HOLONAV_QI_SHIM}" _shim_key)
# How it is built (the options below): a change here is a new cache entry.
# -O1: libqi's build is ~15 min of a fresh machine's CI at -O3; a call's cost over qi is
# syscalls and thread hand-offs (docs/benchmarks.md), not libqi's own code.
set(_recipe "Release;-O1;BUILD_TESTING=OFF;WITH_SYSTEMD=OFF")
# The target architecture too (x86_64-linux-gnu here, i386-linux-gnu in the robot's root,
# module/tools/robot_build.sh): one cache folder may serve both.
string(SHA256 _key "${_source_key}|${_shim_key}|${_recipe}|${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}|boost-${Boost_VERSION}|${CMAKE_CXX_LIBRARY_ARCHITECTURE}")
string(SUBSTRING "${_key}" 0 16 _key)
set(HOLONAV_LIBQI_PREFIX "${HOLONAV_LIBQI_CACHE}/libqi-${HOLONAV_LIBQI_VERSION}-${_key}")
set(_stamp "${HOLONAV_LIBQI_PREFIX}/holonav-libqi.stamp")

function(_holonav_run what log)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_FILE "${log}" ERROR_FILE "${log}.err")
  if(NOT rc EQUAL 0)
    file(READ "${log}.err" err)
    string(LENGTH "${err}" n)
    if(n GREATER 4000)
      math(EXPR from "${n} - 4000")
      string(SUBSTRING "${err}" ${from} 4000 err)
    endif()
    message(FATAL_ERROR "libqi: ${what} failed (${rc}); logs: ${log}, ${log}.err\n${err}")
  endif()
endfunction()

file(MAKE_DIRECTORY "${HOLONAV_LIBQI_CACHE}")
# Two configures at once (two build trees) build it once: the second waits here.
file(LOCK "${HOLONAV_LIBQI_CACHE}/libqi.lock" GUARD FILE TIMEOUT 7200)
if(NOT EXISTS "${_stamp}")
  if(EXISTS "${HOLONAV_LIBQI_PREFIX}")
    message(STATUS "libqi: removing the incomplete cache entry ${HOLONAV_LIBQI_PREFIX}")
    file(REMOVE_RECURSE "${HOLONAV_LIBQI_PREFIX}")
  endif()
  if(HOLONAV_LIBQI_SOURCE STREQUAL "git")
    FetchContent_Declare(holonav_libqi GIT_REPOSITORY "${HOLONAV_LIBQI_REPOSITORY}"
                         GIT_TAG "${HOLONAV_LIBQI_COMMIT}")
  elseif(IS_DIRECTORY "${HOLONAV_LIBQI_SOURCE}")
    FetchContent_Declare(holonav_libqi SOURCE_DIR "${HOLONAV_LIBQI_SOURCE}")
  else()
    FetchContent_Declare(holonav_libqi URL "${HOLONAV_LIBQI_SOURCE}" URL_HASH SHA256=${_source_key}
                         DOWNLOAD_EXTRACT_TIMESTAMP TRUE)
  endif()
  FetchContent_GetProperties(holonav_libqi)
  if(NOT holonav_libqi_POPULATED)
    FetchContent_Populate(holonav_libqi)
  endif()
  set(_build "${CMAKE_BINARY_DIR}/libqi-build")
  file(REMOVE_RECURSE "${_build}")
  file(MAKE_DIRECTORY "${_build}")
  message(STATUS "libqi ${HOLONAV_LIBQI_VERSION}: building it once into ${HOLONAV_LIBQI_PREFIX} "
                 "(${HOLONAV_LIBQI_JOBS} jobs; about 1 500 s of CPU; log: ${_build}/build.log)")
  string(TIMESTAMP _t0 "%s")
  set(_launcher "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(_launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
  endif()
  _holonav_run(configure "${_build}/configure.log"
    "${CMAKE_COMMAND}" -S "${holonav_libqi_SOURCE_DIR}" -B "${_build}"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG"
    -DBUILD_TESTING=OFF -DWITH_SYSTEMD=OFF
    "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}" ${_launcher}
    "-DCMAKE_CXX_FLAGS=-include ${HOLONAV_QI_SHIM}"
    "-DBoost_DIR=${Boost_DIR}" "-DCMAKE_INSTALL_PREFIX=${HOLONAV_LIBQI_PREFIX}"
    -DCMAKE_INSTALL_LIBDIR=lib)
  _holonav_run(build "${_build}/build.log"
    "${CMAKE_COMMAND}" --build "${_build}" -j "${HOLONAV_LIBQI_JOBS}")
  _holonav_run(install "${_build}/install.log" "${CMAKE_COMMAND}" --install "${_build}")
  string(TIMESTAMP _t1 "%s")
  math(EXPR _seconds "${_t1} - ${_t0}")
  file(WRITE "${_stamp}" "libqi ${HOLONAV_LIBQI_VERSION}\nsource ${HOLONAV_LIBQI_SOURCE}\n"
                         "key ${_key}\nboost ${Boost_VERSION}\nbuilt in ${_seconds} s\n")
  message(STATUS "libqi: built and installed in ${_seconds} s")
  file(REMOVE_RECURSE "${_build}")
else()
  message(STATUS "libqi ${HOLONAV_LIBQI_VERSION}: from the cache, ${HOLONAV_LIBQI_PREFIX}")
endif()
file(LOCK "${HOLONAV_LIBQI_CACHE}/libqi.lock" RELEASE)

find_package(qi REQUIRED CONFIG PATHS "${HOLONAV_LIBQI_PREFIX}" NO_DEFAULT_PATH)
file(STRINGS "${_stamp}" _stamp_boost REGEX "^boost ")
if(NOT _stamp_boost STREQUAL "boost ${Boost_VERSION}")
  message(FATAL_ERROR "libqi in ${HOLONAV_LIBQI_PREFIX} was built with ${_stamp_boost}, this "
                      "project uses Boost ${Boost_VERSION}: one Boost per process")
endif()

# libqi 2.5.7.1's headers (NAOqi 2.5, Pepper's API level): the adapter is also compiled against
# them with -fsyntax-only, so code that only works with libqi 4.x fails the build here.
set(_h25_tarball "${_third_party}/libqi-2.5.7.1.tar.gz")
if(EXISTS "${_h25_tarball}")
  FetchContent_Declare(holonav_libqi25 URL "${_h25_tarball}" URL_HASH SHA256=${HOLONAV_LIBQI_25_SHA256}
                       DOWNLOAD_EXTRACT_TIMESTAMP TRUE)
else()
  FetchContent_Declare(holonav_libqi25 GIT_REPOSITORY "${HOLONAV_LIBQI_REPOSITORY}"
                       GIT_TAG "${HOLONAV_LIBQI_25_COMMIT}")
endif()
FetchContent_GetProperties(holonav_libqi25)
if(NOT holonav_libqi25_POPULATED)
  FetchContent_Populate(holonav_libqi25)
endif()
# Its qi/config.hpp is generated by qibuild: a shared build defines nothing.
set(HOLONAV_LIBQI_25_HEADERS "${holonav_libqi25_SOURCE_DIR}")
set(HOLONAV_LIBQI_25_CONFIG "${CMAKE_BINARY_DIR}/libqi-2.5-config")
file(WRITE "${HOLONAV_LIBQI_25_CONFIG}/qi/config.hpp" "/* qi_STATIC_BUILD is not defined: a shared libqi */\n")
