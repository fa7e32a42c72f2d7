#pragma once
/// A small streaming JSON writer for reports (`--json`, summary.json, gains files). Start-up/offline code only.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace firmware::json {

inline std::string escape(std::string_view s) {
  std::string o;
  o.reserve(s.size() + 2);
  o += '"';
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  o += '"';
  return o;
}

/// Numbers with 17 significant digits (round-trip exact); non-finite values become null.
inline std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

template <typename Derived>
std::string matrix(const Eigen::MatrixBase<Derived>& m) {
  std::string o = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (r) o += ",";
    if (m.cols() == 1) {
      o += number(m(r, 0));
      continue;
    }
    o += "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (c) o += ",";
      o += number(m(r, c));
    }
    o += "]";
  }
  return o + "]";
}

/// Row vector printed flat even when it is a 1×N matrix.
template <typename Derived>
std::string vector(const Eigen::MatrixBase<Derived>& v) {
  std::string o = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) o += ",";
    o += number(v(i));
  }
  return o + "]";
}

/// Object builder: obj.add("k", raw_json) ... obj.str().
class Object {
 public:
  Object& raw(std::string_view key, std::string_view json_value) {
    body_ += body_.empty() ? "" : ",";
    body_ += escape(key);
    body_ += ":";
    body_ += json_value;
    return *this;
  }
  Object& num(std::string_view key, double v) { return raw(key, number(v)); }
  Object& str(std::string_view key, std::string_view v) { return raw(key, escape(v)); }
  Object& boolean(std::string_view key, bool v) { return raw(key, v ? "true" : "false"); }
  [[nodiscard]] std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

inline std::string array(const std::vector<std::string>& items) {
  std::string o = "[";
  for (std::size_t i = 0; i < items.size(); ++i) o += (i ? "," : "") + items[i];
  return o + "]";
}

}  // namespace firmware::json
