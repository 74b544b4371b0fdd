// A report for the report writer: JSON for machines, Markdown for people.
#pragma once

#include <string>

namespace rgbdflow {

struct Report {
  std::string name;      ///< file stem, e.g. "registration"
  std::string json;      ///< a complete JSON document
  std::string markdown;  ///< a complete Markdown document (tables)
};

}  // namespace rgbdflow
