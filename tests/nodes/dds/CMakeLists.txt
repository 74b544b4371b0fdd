# DDS tests: converters, load-time errors, pub/sub in one process (intra-process
# delivery off) and across processes, killed subscriber, telemetry, echo; with the
# executor: the two-process split example and `rgbdflow monitor`.
if(NOT RGBDFLOW_BUILD_DDS OR NOT TARGET rgbdflow_dds)
  return()
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core)

add_executable(dds_peer dds_peer.cpp)
target_link_libraries(dds_peer PRIVATE rgbdflow_dds_internal)
rgbdflow_set_warnings(dds_peer)

rgbdflow_add_gtest(NAME dds_pubsub_test SOURCES dds_pubsub_test.cpp
  LIBS rgbdflow_dds_internal opencv_core LABELS dds TIMEOUT 120)
target_compile_definitions(dds_pubsub_test PRIVATE DDS_PEER_PATH="$<TARGET_FILE:dds_peer>")
add_dependencies(dds_pubsub_test dds_peer)
