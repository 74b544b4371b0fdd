# The node test harness (rgbdflow/graph/harness.hpp, rgbdflow::harness): one node
# through its real plugin, single-threaded, for the tests of node types in and out of
# this tree. A tool for tests, not part of the runtime; it aligns inputs with the
# executor's own code (graph/src/align.hpp, exported by librgbdflow_graph).
rgbdflow_add_public_library(rgbdflow_harness harness src/harness.cpp)
target_include_directories(rgbdflow_harness PRIVATE ${PROJECT_SOURCE_DIR}/graph/src)
target_link_libraries(rgbdflow_harness PUBLIC rgbdflow_graph)
