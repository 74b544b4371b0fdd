// A single image payload (previews, plots, debug views) for the image writer.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace rgbdflow {

struct Image {
  cv::Mat image;     ///< CV_8U / CV_16U with 1, 3 (BGR) or 4 channels, or CV_32FC1 depth [m]
  std::string name;  ///< optional label, e.g. "depth", usable in file patterns as {name}
};

}  // namespace rgbdflow
