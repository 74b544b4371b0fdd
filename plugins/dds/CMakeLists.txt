# DDS transport (Fast DDS 2.9): topic types generated from schemas/msgs/*.idl at
# build time, the rgbdflow_dds library (participant, converters, writer threads,
# telemetry, readers), the `dds` runtime extension and the `dds_subscribe` source.
if(NOT RGBDFLOW_BUILD_DDS)
  return()
endif()

find_package(fastcdr QUIET)
find_package(fastrtps 2.9 QUIET)
find_program(RGBDFLOW_FASTDDSGEN fastddsgen)
if(NOT fastcdr_FOUND OR NOT fastrtps_FOUND OR NOT RGBDFLOW_FASTDDSGEN)
  message(FATAL_ERROR "RGBDFLOW_BUILD_DDS is ON but Fast DDS 2.9 (fastcdr ${fastcdr_FOUND}, fastrtps "
                      "${fastrtps_FOUND}) or fastddsgen (${RGBDFLOW_FASTDDSGEN}) is missing: install them "
                      "with `tools/setup --dds`, or configure with -DRGBDFLOW_BUILD_DDS=OFF (no dds plugin, "
                      "no `publish:`, no `rgbdflow monitor`)")
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)

# --- IDL -> C++ (one fastddsgen call per file, ~1 s each, into the build tree) ---
get_filename_component(RGBDFLOW_MSGS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../schemas/msgs ABSOLUTE)
set(RGBDFLOW_MSGS
  Common Pose RelativePose TrajectorySample FeatureStats RegistrationReport ReportText
  PointCloud Mesh Image MapUpdate BoxMeasurement Telemetry)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/msgs)
file(MAKE_DIRECTORY ${gen_dir}/rgbdflow_msgs)
set(gen_sources "")
foreach(msg ${RGBDFLOW_MSGS})
  set(out ${gen_dir}/rgbdflow_msgs/${msg}.cxx ${gen_dir}/rgbdflow_msgs/${msg}PubSubTypes.cxx
          ${gen_dir}/rgbdflow_msgs/${msg}.h ${gen_dir}/rgbdflow_msgs/${msg}PubSubTypes.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${RGBDFLOW_FASTDDSGEN} -replace -I ${RGBDFLOW_MSGS_DIR} -d ${gen_dir}/rgbdflow_msgs
            ${RGBDFLOW_MSGS_DIR}/${msg}.idl > /dev/null
    DEPENDS ${RGBDFLOW_MSGS_DIR}/${msg}.idl ${RGBDFLOW_MSGS_DIR}/Common.idl
    WORKING_DIRECTORY ${RGBDFLOW_MSGS_DIR}
    COMMENT "fastddsgen ${msg}.idl"
    VERBATIM)
  list(APPEND gen_sources ${gen_dir}/rgbdflow_msgs/${msg}.cxx ${gen_dir}/rgbdflow_msgs/${msg}PubSubTypes.cxx)
endforeach()
set_source_files_properties(${gen_sources} PROPERTIES COMPILE_OPTIONS "-w")

# --- rgbdflow_dds: shared by the extension, dds_subscribe, the monitor, tests, bench.
# Its public headers (include/rgbdflow/dds) carry no Fast DDS types.
add_library(rgbdflow_dds SHARED
  ${gen_sources}
  src/options.cpp
  src/participant.cpp
  src/image_codec.cpp
  src/direct_types.cpp
  src/converters.cpp
  src/topic_writer.cpp
  src/packet_reader.cpp
  src/telemetry.cpp
  src/monitor.cpp
  src/dds_extension.cpp)
add_library(rgbdflow::dds ALIAS rgbdflow_dds)
set_target_properties(rgbdflow_dds PROPERTIES CXX_VISIBILITY_PRESET default VISIBILITY_INLINES_HIDDEN OFF)
target_include_directories(rgbdflow_dds
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${gen_dir})
target_link_libraries(rgbdflow_dds PUBLIC rgbdflow_payloads PRIVATE fastrtps fastcdr opencv_imgcodecs Threads::Threads)
rgbdflow_set_warnings(rgbdflow_dds)
install(TARGETS rgbdflow_dds LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# For tests and benchmarks that use Fast DDS and the generated types directly.
add_library(rgbdflow_dds_internal INTERFACE)
target_include_directories(rgbdflow_dds_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src ${gen_dir})
target_link_libraries(rgbdflow_dds_internal INTERFACE rgbdflow_dds fastrtps fastcdr)

# --- plugins ---
rgbdflow_add_node(NAME dds KIND ext SOURCES ext_dds.cpp LIBS rgbdflow_dds)
rgbdflow_add_node(NAME dds_subscribe SOURCES dds_subscribe_node.cpp LIBS rgbdflow_dds)
