# DDS tests: converters, load-time errors, pub/sub in one process (intra-process
# delivery off) and across processes, killed subscriber, telemetry, echo; with the
# executor: the two-process split example and `rgbdflow monitor`.
if(NOT RGBDFLOW_BUILD_DDS)
  return()
endif()
if(NOT TARGET rgbdflow_dds)
  message(STATUS "tests/integration/dds: not built: it needs the dds plugin (plugins/dds), not in this build")
  return()
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)
rgbdflow_have_nodes(dds_nodes_ok "the DDS graph tests" synthetic_rgbd gt_pose trajectory_writer)

add_executable(dds_peer dds_peer.cpp)
target_link_libraries(dds_peer PRIVATE rgbdflow_dds_internal)
rgbdflow_set_warnings(dds_peer)

rgbdflow_add_gtest(NAME dds_pubsub_test SOURCES dds_pubsub_test.cpp
  LIBS rgbdflow_dds_internal opencv_core LABELS dds TIMEOUT 120)
target_compile_definitions(dds_pubsub_test PRIVATE DDS_PEER_PATH="$<TARGET_FILE:dds_peer>"
  DDS_PROFILE_DIR="${PROJECT_SOURCE_DIR}/plugins/dds/profiles")
add_dependencies(dds_pubsub_test dds_peer)

# Needs the rgbdflow CLI (with `monitor`) and the example's node plugins.
if(TARGET rgbdflow AND dds_nodes_ok)
  rgbdflow_add_gtest(NAME dds_split_test SOURCES dds_split_test.cpp LABELS dds TIMEOUT 180)
  target_compile_definitions(dds_split_test PRIVATE RGBDFLOW_BIN="$<TARGET_FILE:rgbdflow>"
    RGBDFLOW_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")
  add_dependencies(dds_split_test rgbdflow rgbdflow_ext_dds rgbdflow_node_dds_subscribe
    rgbdflow_node_synthetic_rgbd rgbdflow_node_gt_pose rgbdflow_node_trajectory_writer)
endif()

if(dds_nodes_ok)
  rgbdflow_add_gtest(NAME dds_graph_test SOURCES dds_graph_test.cpp LIBS rgbdflow_dds LABELS dds TIMEOUT 120)
  target_compile_definitions(dds_graph_test PRIVATE DDS_PEER_PATH="$<TARGET_FILE:dds_peer>")
  add_dependencies(dds_graph_test dds_peer rgbdflow_ext_dds rgbdflow_node_dds_subscribe rgbdflow_node_synthetic_rgbd
    rgbdflow_node_gt_pose)
endif()

rgbdflow_add_gtest(NAME dds_wire_test SOURCES dds_wire_test.cpp
  LIBS rgbdflow_dds_internal opencv_core LABELS dds TIMEOUT 60)

# Interoperability with Eclipse Cyclone DDS (cyclonedds-dev, tools/setup): a plain
# Cyclone C reader with the IDL compiled by Cyclone's idlc. Without Cyclone the test
# is still built and skips itself, saying why.
if(TARGET rgbdflow AND dds_nodes_ok)
  find_package(CycloneDDS QUIET CONFIG)
  set(cyclone_reader "")
  if(CycloneDDS_FOUND AND COMMAND idlc_generate)
    get_filename_component(msgs_dir ${PROJECT_SOURCE_DIR}/schemas/msgs ABSOLUTE)
    idlc_generate(TARGET rgbdflow_cyclone_msgs
      FILES ${msgs_dir}/Common.idl ${msgs_dir}/Pose.idl ${msgs_dir}/Telemetry.idl
      INCLUDES ${msgs_dir})
    add_executable(cyclone_reader cyclone_reader.c)
    target_link_libraries(cyclone_reader PRIVATE rgbdflow_cyclone_msgs CycloneDDS::ddsc)
    set(cyclone_reader $<TARGET_FILE:cyclone_reader>)
  else()
    message(STATUS "Cyclone DDS not found: dds_interop_test will skip (apt-get install cyclonedds-dev)")
  endif()
  rgbdflow_add_gtest(NAME dds_interop_test SOURCES dds_interop_test.cpp LABELS dds TIMEOUT 240)
  target_compile_definitions(dds_interop_test PRIVATE RGBDFLOW_BIN="$<TARGET_FILE:rgbdflow>"
    CYCLONE_READER="${cyclone_reader}")
  add_dependencies(dds_interop_test rgbdflow rgbdflow_ext_dds rgbdflow_node_synthetic_rgbd
    rgbdflow_node_gt_pose rgbdflow_node_trajectory_writer)
  if(TARGET cyclone_reader)
    add_dependencies(dds_interop_test cyclone_reader)
  endif()
endif()
