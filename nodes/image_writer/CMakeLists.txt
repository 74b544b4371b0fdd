# image_writer: sink writing one PNG per Image message.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgcodecs)
rgbdflow_add_node(NAME image_writer SOURCES image_writer_node.cpp LIBS rgbdflow::payloads rgbdflow_io opencv_imgcodecs)
