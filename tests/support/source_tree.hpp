#pragma once
// The source tree's root (ROV_SOURCE_DIR, defined for every test target) and paths in it, defined once for
// every test source: a unity build compiles several of them in one unit, where two definitions of one name
// clash.
#include <string>

namespace rov_test {

inline const std::string kRoot = ROV_SOURCE_DIR;

/// A path in the source tree: src("firmware/config/lqi_default.toml").
inline std::string src(const std::string& rel) {
  return kRoot + "/" + rel;
}

}  // namespace rov_test
