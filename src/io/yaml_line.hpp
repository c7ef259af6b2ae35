#pragma once
// The 1-based line of a YAML node, or 0 where it has none (an undefined node, or one
// built in memory): what every config error names. Shared by the config and sweep-file
// readers (src/io only: yaml-cpp stays there).
#include <yaml-cpp/yaml.h>

namespace roeopt {

inline int line_of(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

}  // namespace roeopt
