# Out-of-tree node check (see CMakeLists.txt), both ways the package is found:
#   1. the build tree itself (-DCMAKE_PREFIX_PATH=<build dir>): exported targets,
#      the build-tree config, the build tree's CLI;
#   2. an install prefix: the installed config and the installed CLI, which searches
#      only its own prefix and $RGBDFLOW_PLUGIN_PATH (never the build tree).
# Fails with the failing step's output.
function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n${out}\n${err}")
  endif()
  set(STEP_OUTPUT "${out}" PARENT_SCOPE)
endfunction()

function(expect_in text what)
  foreach(expected ${ARGN})
    string(FIND "${text}" "${expected}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "${what} does not show '${expected}':\n${text}")
    endif()
  endforeach()
endfunction()

# Builds examples/custom_node in <dir> against <prefix>, loads it with <cli>.
function(build_and_inspect label dir prefix cli)
  step("${label}: configure" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${dir} -DCMAKE_PREFIX_PATH=${prefix}
       -DCMAKE_BUILD_TYPE=Release)
  step("${label}: build" ${CMAKE_COMMAND} --build ${dir})
  if(NOT EXISTS ${dir}/rgbdflow_node_depth_gain.so)
    message(FATAL_ERROR "${label}: the out-of-tree build did not produce rgbdflow_node_depth_gain.so")
  endif()
  set(ENV{RGBDFLOW_PLUGIN_PATH} ${dir})
  step("${label}: inspect" ${cli} inspect depth_gain)
  expect_in("${STEP_OUTPUT}" "${label}: `rgbdflow inspect depth_gain`" "gain" "RgbdFrame" "0.5")
  unset(ENV{RGBDFLOW_PLUGIN_PATH})
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})

# 1. Against the build tree.
build_and_inspect("build tree" ${WORK_DIR}/build-tree ${BUILD_DIR} ${BUILD_DIR}/bin/rgbdflow)

# 2. Against an install prefix.
set(prefix ${WORK_DIR}/prefix)
step(install ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
if(NOT EXISTS ${prefix}/lib/cmake/rgbdflow/rgbdflowTargets.cmake)
  message(FATAL_ERROR "the install has no lib/cmake/rgbdflow/rgbdflowTargets.cmake")
else()
  file(READ ${prefix}/lib/cmake/rgbdflow/rgbdflowConfig.cmake installed_config)
  string(FIND "${installed_config}" "${BUILD_DIR}/lib" at)
  string(FIND "${installed_config}" "${RGBDFLOW_SOURCE}/cmake" at_source)
  if(NOT at EQUAL -1 OR NOT at_source EQUAL -1)
    message(FATAL_ERROR "the installed rgbdflowConfig.cmake refers to the build tree:\n${installed_config}")
  endif()
endif()
build_and_inspect("install prefix" ${WORK_DIR}/build-installed ${prefix} ${prefix}/bin/rgbdflow)

# The installed CLI's plugin search path: its own prefix only (no build tree), and
# it finds the installed plugins there.
unset(ENV{RGBDFLOW_PLUGIN_PATH})
step("installed nodes" ${prefix}/bin/rgbdflow nodes)
expect_in("${STEP_OUTPUT}" "installed `rgbdflow nodes`" "${prefix}/lib/rgbdflow" "synthetic_rgbd")
string(FIND "${STEP_OUTPUT}" "${BUILD_DIR}/lib" at)
if(NOT at EQUAL -1)
  message(FATAL_ERROR "the installed rgbdflow searches the build tree:\n${STEP_OUTPUT}")
endif()
message(STATUS "out-of-tree node built and loaded against the build tree and the install prefix")
