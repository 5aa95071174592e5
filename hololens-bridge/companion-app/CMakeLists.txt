# The HoloLens 2 companion app's core (plain C#, Core/) with its CLI (Cli/) and tests (Tests/),
# built with Debian's Mono (mcs) and run with nunit-console under ctest: tests named companion_*.
# The Unity project (Unity/) is built in Unity on Windows, not here (README: HoloLens 2).
find_program(HOLONAV_MCS mcs)
find_program(HOLONAV_NUNIT nunit-console)
set(_json /usr/lib/cli/Newtonsoft.Json-5.0/Newtonsoft.Json.dll)
set(_nunit /usr/lib/cli/nunit.framework-2.6.3/nunit.framework.dll)
if(NOT HOLONAV_MCS OR NOT HOLONAV_NUNIT OR NOT EXISTS ${_json} OR NOT EXISTS ${_nunit})
  message(WARNING "Mono (mcs), nunit-console, Newtonsoft.Json or NUnit missing: the companion tests "
                  "fail until they are installed (./run test installs them)")
  add_test(NAME companion_core_needs_mono COMMAND sh -c "echo 'the companion tests need Mono: apt-get \
install mono-mcs mono-devel nunit-console libnunit-cil-dev libnewtonsoft-json-cil-dev' >&2; exit 1")
  return()
endif()

set(_out ${CMAKE_CURRENT_BINARY_DIR})
file(GLOB _core CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/Core/*.cs)
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/Tests/*.cs)
set(_cli ${CMAKE_CURRENT_SOURCE_DIR}/Cli/Program.cs)
add_custom_command(
  OUTPUT ${_out}/HoloNav.Companion.Core.dll ${_out}/Newtonsoft.Json.dll ${_out}/nunit.framework.dll
  COMMAND ${HOLONAV_MCS} -langversion:7 -warnaserror -target:library -out:${_out}/HoloNav.Companion.Core.dll
          -r:${_json} ${_core}
  COMMAND ${CMAKE_COMMAND} -E copy ${_json} ${_nunit} ${_out}
  DEPENDS ${_core} COMMENT "mcs: the companion app's core")
add_custom_command(
  OUTPUT ${_out}/holonav-companion.exe
  COMMAND ${HOLONAV_MCS} -langversion:7 -warnaserror -out:${_out}/holonav-companion.exe
          -r:${_out}/HoloNav.Companion.Core.dll -r:${_json} -r:System.Core.dll ${_cli}
  DEPENDS ${_cli} ${_out}/HoloNav.Companion.Core.dll COMMENT "mcs: holonav-companion")
add_custom_command(
  OUTPUT ${_out}/HoloNav.Companion.Tests.dll
  COMMAND ${HOLONAV_MCS} -langversion:7 -nowarn:4014 -warnaserror -target:library
          -out:${_out}/HoloNav.Companion.Tests.dll -r:${_out}/HoloNav.Companion.Core.dll -r:${_json}
          -r:${_nunit} -r:System.Core.dll ${_tests}
  DEPENDS ${_tests} ${_out}/HoloNav.Companion.Core.dll COMMENT "mcs: the companion app's tests")
add_custom_target(holonav_companion_app ALL DEPENDS ${_out}/HoloNav.Companion.Tests.dll
                  ${_out}/holonav-companion.exe)

if(HOLONAV_BUILD_TESTS)
  foreach(_fixture FramesTests FloorFitTests MeshTests ConnectionPartsTests EndToEndTests)
    string(TOLOWER ${_fixture} _name)
    add_test(NAME companion_${_name}
             COMMAND ${HOLONAV_NUNIT} -nologo -noshadow -run:HoloNav.Companion.Tests.${_fixture}
                     -xml:${_out}/${_fixture}.xml ${_out}/HoloNav.Companion.Tests.dll
             WORKING_DIRECTORY ${_out})
    set_tests_properties(companion_${_name} PROPERTIES TIMEOUT 300 LABELS companion
                         ENVIRONMENT "HOLONAV_BIN=$<TARGET_FILE:holonav>")
  endforeach()
endif()
