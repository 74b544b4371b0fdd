# pauta: global scale by point-pair distance ratios + iterative 3-sigma rule (eqs. 3-5).
add_library(rgbdflow_pauta_algo STATIC algo/pauta.cpp)
target_include_directories(rgbdflow_pauta_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rgbdflow_pauta_algo PUBLIC Eigen3::Eigen)
rgbdflow_set_warnings(rgbdflow_pauta_algo)

rgbdflow_add_node(NAME pauta SOURCES pauta_node.cpp LIBS rgbdflow::payloads rgbdflow_pauta_algo)
