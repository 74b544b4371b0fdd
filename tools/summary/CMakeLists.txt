# rgbdflow_summary: the end-of-run summary table of a MetricsSnapshot (presentation,
# not runtime); used by `rgbdflow run`, the soak benchmark and the runtime tests.
add_library(rgbdflow_summary STATIC src/summary.cpp)
add_library(rgbdflow::summary ALIAS rgbdflow_summary)
set_target_properties(rgbdflow_summary PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rgbdflow_summary PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rgbdflow_summary PUBLIC rgbdflow_node PRIVATE fmt::fmt)
rgbdflow_set_warnings(rgbdflow_summary)
