# CMake helpers of this source tree (not installed): test registration, algorithm
# libraries, per-node tests. Included by the top-level CMakeLists.txt.

# rgbdflow_add_gtest(NAME <name> SOURCES <files...> [LIBS <targets...>] [LABELS <labels...>]
#                    [TIMEOUT <s>])
# A GoogleTest program registered with ctest; nothing when RGBDFLOW_BUILD_TESTS is OFF.
function(rgbdflow_add_gtest)
  if(NOT RGBDFLOW_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE rgbdflow_graph rgbdflow_harness GTest::gtest GTest::gtest_main ${ARG_LIBS})
  # Header-only helpers shared by tests of several folders (tests/support).
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  rgbdflow_set_warnings(${ARG_NAME})
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "RGBDFLOW_TEST_DATA=${PROJECT_SOURCE_DIR}/../shared/data;RGBDFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(ARG_LABELS)
    set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# rgbdflow_add_algo(NAME <lib> [SOURCES <files...>] [DEPS <public targets...>]
#                   [PRIVATE_DEPS <targets...>])
# One algorithm library, algo/<lib>/: target rgbdflow_<lib> (static, position
# independent; INTERFACE when it has no sources) with algo/<lib>/include as its public
# include directory; its tests/ folder is added when tests are built. An algorithm
# library never links the runtime (rgbdflow_graph).
function(rgbdflow_add_algo)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target rgbdflow_${ARG_NAME})
  if(ARG_SOURCES)
    add_library(${target} STATIC ${ARG_SOURCES})
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    rgbdflow_set_warnings(${target})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
  endif()
  if(RGBDFLOW_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
    add_subdirectory(tests)
  endif()
endfunction()

# rgbdflow_add_node_test([NAME <name>] SOURCES <files...> [LIBS <targets...>] [TIMEOUT <s>])
# The test of the node in this folder (default name <type>_node_test), through the
# real plugin with rgbdflow::Harness: built after the plugin, linked with the
# payload registrations. Call after rgbdflow_add_node.
function(rgbdflow_add_node_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT RGBDFLOW_BUILD_TESTS)
    return()
  endif()
  get_filename_component(type ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  if(NOT ARG_NAME)
    set(ARG_NAME ${type}_node_test)
  endif()
  set(timeout_arg)
  if(ARG_TIMEOUT)
    set(timeout_arg TIMEOUT ${ARG_TIMEOUT})
  endif()
  rgbdflow_add_gtest(NAME ${ARG_NAME} SOURCES ${ARG_SOURCES} LIBS rgbdflow::payloads ${ARG_LIBS} ${timeout_arg})
  add_dependencies(${ARG_NAME} ${RGBDFLOW_LAST_NODE_TARGET})
endfunction()

# rgbdflow_requires_nodes(<type>... | ALL)
# At the top of a test or bench folder that runs node plugins: when the build leaves one of these
# node types out (RGBDFLOW_NODES; ALL: any subset), prints which tests are not built and
# why, and returns from the folder, so a subset build names every test it skips.
# Otherwise sets `required_node_targets` (the plugin targets, for add_dependencies;
# with ALL, every node and extension plugin of the build).
macro(rgbdflow_requires_nodes)
  set(_rgbdflow_missing)
  set(required_node_targets)
  foreach(_rgbdflow_node ${ARGN})
    if(_rgbdflow_node STREQUAL "ALL")
      if(RGBDFLOW_NODES)
        list(APPEND _rgbdflow_missing "every node type (RGBDFLOW_NODES selects a subset)")
      endif()
      get_property(_rgbdflow_all GLOBAL PROPERTY RGBDFLOW_PLUGIN_TARGETS)
      list(APPEND required_node_targets ${_rgbdflow_all})
    elseif(TARGET rgbdflow_node_${_rgbdflow_node})
      list(APPEND required_node_targets rgbdflow_node_${_rgbdflow_node})
    else()
      list(APPEND _rgbdflow_missing ${_rgbdflow_node})
    endif()
  endforeach()
  if(_rgbdflow_missing)
    file(RELATIVE_PATH _rgbdflow_dir ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
    list(JOIN _rgbdflow_missing ", " _rgbdflow_missing)
    message(STATUS "${_rgbdflow_dir}: not built: it needs ${_rgbdflow_missing}, not in this build")
    return()
  endif()
endmacro()

# rgbdflow_have_nodes(<out-var> <what> <type>...)
# Sets <out-var> to whether every node type is in the build; when one is not, prints
# that <what> (a test's name) is not built and which types it lacks.
function(rgbdflow_have_nodes out what)
  set(missing)
  foreach(node ${ARGN})
    if(NOT TARGET rgbdflow_node_${node})
      list(APPEND missing ${node})
    endif()
  endforeach()
  if(missing)
    list(JOIN missing ", " missing)
    message(STATUS "${what}: not built: it needs ${missing}, not in this build")
    set(${out} FALSE PARENT_SCOPE)
  else()
    set(${out} TRUE PARENT_SCOPE)
  endif()
endfunction()

# rgbdflow_add_public_library(<name> <export> <sources>...): a shared library of the
# package (rgbdflow::<export>, installed and exported): the calling folder's include/
# as its public headers (installed too), C++20, the project's warnings, SOVERSION 0.
function(rgbdflow_add_public_library name export)
  add_library(${name} SHARED ${ARGN})
  add_library(rgbdflow::${export} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${export} OUTPUT_NAME ${name}
    VERSION ${PROJECT_VERSION} SOVERSION 0
    CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${name} PUBLIC cxx_std_20)
  rgbdflow_set_warnings(${name})
  install(TARGETS ${name} EXPORT rgbdflowTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
