# The node test harness (rgbdflow/graph/harness.hpp, rgbdflow::harness): one node
# through its real plugin, single-threaded, for the tests of node types in and out of
# this tree. A tool for tests, not part of the runtime: it loads and joins through the
# node host (host/), as the executor does, and does not link the runtime.
rgbdflow_add_public_library(rgbdflow_harness harness src/harness.cpp)
target_link_libraries(rgbdflow_harness PUBLIC rgbdflow_host)
