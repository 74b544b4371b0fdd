# besl: rigid registration of scaled SFM points to depth points (eqs. 6-7), Table-2 report.
add_library(rgbdflow_besl_algo STATIC algo/besl.cpp)
target_include_directories(rgbdflow_besl_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rgbdflow_besl_algo PUBLIC Eigen3::Eigen)
rgbdflow_set_warnings(rgbdflow_besl_algo)

find_package(nlohmann_json 3.11 REQUIRED)
rgbdflow_add_node(NAME besl SOURCES besl_node.cpp
  LIBS rgbdflow::payloads rgbdflow_besl_algo nlohmann_json::nlohmann_json)
