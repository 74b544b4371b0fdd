// Payload registration: the name every plain data type of rgbdflow/types has on
// the graph's edges (what ports, `rgbdflow inspect`, the loader's type checks and
// the DDS plugin see). Node adapters include this; algorithms include only the
// plain headers of rgbdflow/types, which know nothing of the runtime.
#pragma once

#include "rgbdflow/graph/message.hpp"
#include "rgbdflow/types/box.hpp"
#include "rgbdflow/types/features.hpp"
#include "rgbdflow/types/image.hpp"
#include "rgbdflow/types/planes.hpp"
#include "rgbdflow/types/quality.hpp"
#include "rgbdflow/types/report.hpp"
#include "rgbdflow/types/camera.hpp"
#include "rgbdflow/types/cloud.hpp"
#include "rgbdflow/types/pose.hpp"
#include "rgbdflow/types/rgbd.hpp"
#include "rgbdflow/types/sfm.hpp"
#include "rgbdflow/types/stereo.hpp"
#include "rgbdflow/types/synthetic.hpp"
#include "rgbdflow/types/tsdf.hpp"

RGBDFLOW_PAYLOAD(rgbdflow::BoxMeasurement, "BoxMeasurement");
RGBDFLOW_PAYLOAD(rgbdflow::Features, "Features");
RGBDFLOW_PAYLOAD(rgbdflow::Matches, "Matches");
RGBDFLOW_PAYLOAD(rgbdflow::DetectDecision, "DetectDecision");
RGBDFLOW_PAYLOAD(rgbdflow::Image, "Image");
RGBDFLOW_PAYLOAD(rgbdflow::Planes, "Planes");
RGBDFLOW_PAYLOAD(rgbdflow::PlaneQualities, "PlaneQualities");
RGBDFLOW_PAYLOAD(rgbdflow::PlaneMap, "PlaneMap");
RGBDFLOW_PAYLOAD(rgbdflow::PlaneBoundaries, "PlaneBoundaries");
RGBDFLOW_PAYLOAD(rgbdflow::Quality, "Quality");
RGBDFLOW_PAYLOAD(rgbdflow::Report, "Report");
RGBDFLOW_PAYLOAD(rgbdflow::RgbdFrame, "RgbdFrame");
RGBDFLOW_PAYLOAD(rgbdflow::PoseStamped, "PoseStamped");
RGBDFLOW_PAYLOAD(rgbdflow::RelativePose, "RelativePose");
RGBDFLOW_PAYLOAD(rgbdflow::PointCloud, "PointCloud");
RGBDFLOW_PAYLOAD(rgbdflow::TriangleMesh, "TriangleMesh");
RGBDFLOW_PAYLOAD(rgbdflow::TiePoints, "TiePoints");
RGBDFLOW_PAYLOAD(rgbdflow::ScaleEstimate, "ScaleEstimate");
RGBDFLOW_PAYLOAD(rgbdflow::Registration, "Registration");
RGBDFLOW_PAYLOAD(rgbdflow::StereoDepth, "StereoDepth");
RGBDFLOW_PAYLOAD(rgbdflow::SyntheticTruth, "SyntheticTruth");
RGBDFLOW_PAYLOAD(rgbdflow::TsdfMap, "TsdfMap");
RGBDFLOW_PAYLOAD(rgbdflow::MapUpdate, "MapUpdate");
