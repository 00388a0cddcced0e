#include "vision/nesting_depth.hpp"

namespace procam::vision {

NestingScan scanNesting(std::string_view text, NestedSyntax syntax, int limit) {
  switch (syntax) {
    case NestedSyntax::kYaml:
      return scanYamlNesting(text, limit);
    case NestedSyntax::kJson:
      return scanJsonNesting(text, limit, false);
    case NestedSyntax::kStrictJson:
      return scanJsonNesting(text, limit, true);
    case NestedSyntax::kXml:
      return scanXmlNesting(text, limit);
  }
  return {};
}

}  // namespace procam::vision
