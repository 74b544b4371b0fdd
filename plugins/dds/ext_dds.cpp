// Registers the `dds` runtime extension (rgbdflow_ext_dds.so). Implementation and
// YAML options: rgbdflow/dds/extension.hpp, plugins/dds/README.md.
#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/graph/registry.hpp"

RGBDFLOW_EXTENSION(rgbdflow::dds::DdsExtension, "dds")
