# rgbdflow: a typed streaming dataflow framework for RGB-D 3D mapping.
cmake_minimum_required(VERSION 3.20)
project(rgbdflow VERSION 0.1.0 LANGUAGES C CXX)

option(RGBDFLOW_BUILD_TESTS "Build the test suite" ON)
option(RGBDFLOW_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(RGBDFLOW_BUILD_DDS "Build the DDS plugin (Fast DDS)" ON)
option(RGBDFLOW_WERROR "Treat warnings as errors" OFF)
option(RGBDFLOW_USE_CCACHE "Use ccache when found" ON)
option(RGBDFLOW_FUZZ "Build the fuzz targets as libFuzzer binaries (clang; ASan + UBSan on every target)" OFF)
set(RGBDFLOW_SANITIZE "" CACHE STRING "Sanitizers: '', 'thread' or 'address,undefined'")
set(RGBDFLOW_NODES "" CACHE STRING "Build only these node/plugin/test folders (;-list); empty = all")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(RGBDFLOW_USE_CCACHE)
  find_program(RGBDFLOW_CCACHE ccache)
  if(RGBDFLOW_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${RGBDFLOW_CCACHE})
    set(CMAKE_C_COMPILER_LAUNCHER ${RGBDFLOW_CCACHE})
  endif()
endif()

include(GNUInstallDirs)
# Relocatable install: the CLI finds the runtime library, plugins find it too.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/..;$ORIGIN")
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RgbdflowHelpers)
include(RgbdflowInternal)

# Where plugins land in the build tree and in the install prefix; the loader
# searches both (plus $RGBDFLOW_PLUGIN_PATH).
set(RGBDFLOW_BUILD_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/rgbdflow)
set(RGBDFLOW_INSTALL_PLUGIN_DIR ${CMAKE_INSTALL_LIBDIR}/rgbdflow)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

if(RGBDFLOW_SANITIZE)
  add_compile_options(-fsanitize=${RGBDFLOW_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${RGBDFLOW_SANITIZE})
endif()

if(RGBDFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RGBDFLOW_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
  endif()
  # Coverage instrumentation everywhere, libFuzzer's main only in the fuzz targets.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(valijson REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(RGBDFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(algo)
add_subdirectory(sdk)
add_subdirectory(host)
add_subdirectory(graph)
add_subdirectory(testing)
add_subdirectory(nodes)
add_subdirectory(plugins)
add_subdirectory(tools)

# `main_job`: what the README's first command builds, the CLI and the node plugins of
# examples/enhanced_rgbd_mapping.yaml (read from the graph file, so the list follows it).
file(STRINGS examples/enhanced_rgbd_mapping.yaml main_job_lines REGEX "^ +type: [a-z0-9_]+")
set(main_job_targets rgbdflow)
foreach(line ${main_job_lines})
  string(REGEX REPLACE "^ +type: ([a-z0-9_]+).*" "\\1" type "${line}")
  if(TARGET rgbdflow_node_${type})
    list(APPEND main_job_targets rgbdflow_node_${type})
  else()
    message(STATUS "main_job: node type '${type}' of examples/enhanced_rgbd_mapping.yaml is not in this build")
  endif()
endforeach()
list(REMOVE_DUPLICATES main_job_targets)
add_custom_target(main_job)
add_dependencies(main_job ${main_job_targets})

if(RGBDFLOW_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RGBDFLOW_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The package, two ways: find_package(rgbdflow) + rgbdflow_add_node() out of tree,
# against an install prefix (-DCMAKE_PREFIX_PATH=<prefix>) or against this build
# tree itself (-DCMAKE_PREFIX_PATH=<build dir>). tests/integration/custom_node builds
# examples/custom_node both ways.
include(CMakePackageConfigHelpers)
set(RGBDFLOW_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rgbdflow)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/rgbdflowConfigVersion.cmake COMPATIBILITY SameMinorVersion)
# Install prefix: targets from install(EXPORT), helpers next to the config.
install(EXPORT rgbdflowTargets NAMESPACE rgbdflow:: DESTINATION ${RGBDFLOW_PACKAGE_DIR})
set(RGBDFLOW_CONFIG_HELPERS_DIR "\${CMAKE_CURRENT_LIST_DIR}")
set(RGBDFLOW_CONFIG_PLUGIN_DIR "\${PACKAGE_PREFIX_DIR}/${RGBDFLOW_INSTALL_PLUGIN_DIR}")
configure_package_config_file(cmake/rgbdflowConfig.cmake.in
  ${CMAKE_BINARY_DIR}/package/install/rgbdflowConfig.cmake
  INSTALL_DESTINATION ${RGBDFLOW_PACKAGE_DIR})
install(FILES ${CMAKE_BINARY_DIR}/package/install/rgbdflowConfig.cmake ${CMAKE_BINARY_DIR}/rgbdflowConfigVersion.cmake
  cmake/RgbdflowHelpers.cmake DESTINATION ${RGBDFLOW_PACKAGE_DIR})
install(DIRECTORY schemas/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rgbdflow/schemas)
# Build tree: targets from export(EXPORT) (source include dirs, build-tree
# libraries), helpers from the source tree, plugins in build/lib/rgbdflow.
export(EXPORT rgbdflowTargets NAMESPACE rgbdflow:: FILE ${CMAKE_BINARY_DIR}/rgbdflowTargets.cmake)
set(RGBDFLOW_CONFIG_HELPERS_DIR "${PROJECT_SOURCE_DIR}/cmake")
set(RGBDFLOW_CONFIG_PLUGIN_DIR "${RGBDFLOW_BUILD_PLUGIN_DIR}")
configure_package_config_file(cmake/rgbdflowConfig.cmake.in ${CMAKE_BINARY_DIR}/rgbdflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_BINARY_DIR} INSTALL_PREFIX ${CMAKE_BINARY_DIR})
