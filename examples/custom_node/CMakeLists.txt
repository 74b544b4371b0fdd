# An out-of-tree rgbdflow node: find the installed package, one helper call, one .so.
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/rgbdflow/prefix
#   cmake --build build
#   RGBDFLOW_PLUGIN_PATH=$PWD/build rgbdflow inspect depth_gain
cmake_minimum_required(VERSION 3.20)
project(custom_node LANGUAGES CXX)

find_package(rgbdflow 0.1 REQUIRED)

# Builds rgbdflow_node_depth_gain.so in this project's build directory.
set(RGBDFLOW_BUILD_PLUGIN_DIR ${CMAKE_BINARY_DIR})
rgbdflow_add_node(NAME depth_gain SOURCES depth_gain_node.cpp LIBS rgbdflow::payloads)
