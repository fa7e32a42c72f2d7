#include "drivers/dvl_a50/a50_protocol.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

namespace drivers::a50 {

using hal::Status;

namespace {

/// A tiny allocation-free JSON reader over one line (RFC 8259 grammar; strings are compared raw, escapes are
/// accepted but not decoded since no field the driver reads needs them).
class Reader {
 public:
  explicit Reader(std::string_view s) noexcept : s_(s) {}

  void ws() noexcept {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r' || s_[i_] == '\n')) ++i_;
  }
  bool eat(char c) noexcept {
    ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  [[nodiscard]] char peek() noexcept {
    ws();
    return i_ < s_.size() ? s_[i_] : '\0';
  }
  [[nodiscard]] bool at_end() noexcept {
    ws();
    return i_ == s_.size();
  }

  /// String body without quotes (raw, escapes kept).
  bool string(std::string_view& out) noexcept {
    if (!eat('"')) return false;
    const std::size_t start = i_;
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '"') {
        out = s_.substr(start, i_ - start);
        ++i_;
        return true;
      }
      if (static_cast<unsigned char>(c) < 0x20) return false;
      if (c == '\\') {
        if (++i_ >= s_.size()) return false;
        const char e = s_[i_];
        if (e == 'u') {
          for (int k = 0; k < 4; ++k) {
            if (++i_ >= s_.size() || !std::isxdigit(static_cast<unsigned char>(s_[i_]))) return false;
          }
        } else if (std::strchr("\"\\/bfnrt", e) == nullptr || e == '\0') {
          return false;
        }
      }
      ++i_;
    }
    return false;
  }

  bool number(double& out) noexcept {
    ws();
    // JSON number grammar: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
    const std::size_t start = i_;
    std::size_t j = i_;
    if (j < s_.size() && s_[j] == '-') ++j;
    if (j >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[j]))) return false;
    if (s_[j] == '0') {
      ++j;
    } else {
      while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) ++j;
    }
    if (j < s_.size() && s_[j] == '.') {
      ++j;
      if (j >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[j]))) return false;
      while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) ++j;
    }
    if (j < s_.size() && (s_[j] == 'e' || s_[j] == 'E')) {
      ++j;
      if (j < s_.size() && (s_[j] == '+' || s_[j] == '-')) ++j;
      if (j >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[j]))) return false;
      while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) ++j;
    }
    double v = 0.0;
    const auto r = std::from_chars(s_.data() + start, s_.data() + j, v);
    if (r.ptr != s_.data() + j) return false;  // includes out-of-range (ec = result_out_of_range)
    if (r.ec != std::errc() || !std::isfinite(v)) return false;
    out = v;
    i_ = j;
    return true;
  }

  bool literal(std::string_view word) noexcept {
    ws();
    if (s_.substr(i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }

  bool boolean(bool& out) noexcept {
    if (literal("true")) {
      out = true;
      return true;
    }
    if (literal("false")) {
      out = false;
      return true;
    }
    return false;
  }

  /// Skips any value (for unknown fields), bounded nesting.
  bool skip_value(int depth) noexcept {
    if (depth > 16) return false;
    const char c = peek();
    if (c == '"') {
      std::string_view sv;
      return string(sv);
    }
    if (c == '{') {
      eat('{');
      if (eat('}')) return true;
      do {
        std::string_view key;
        if (!string(key) || !eat(':') || !skip_value(depth + 1)) return false;
      } while (eat(','));
      return eat('}');
    }
    if (c == '[') {
      eat('[');
      if (eat(']')) return true;
      do {
        if (!skip_value(depth + 1)) return false;
      } while (eat(','));
      return eat(']');
    }
    if (c == 't' || c == 'f') {
      bool b;
      return boolean(b);
    }
    if (c == 'n') return literal("null");
    double d;
    return number(d);
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

bool integer64(Reader& r, int64_t& out) noexcept {
  double d = 0.0;
  if (!r.number(d)) return false;
  // µs timestamps (~1.7e15) are exact in a double (< 2^53).
  if (d < -9.0e15 || d > 9.0e15) return false;
  out = static_cast<int64_t>(d);
  return true;
}

bool covariance(Reader& r, std::array<double, 9>& out) noexcept {
  if (!r.eat('[')) return false;
  for (int row = 0; row < 3; ++row) {
    if (row > 0 && !r.eat(',')) return false;
    if (!r.eat('[')) return false;
    for (int col = 0; col < 3; ++col) {
      if (col > 0 && !r.eat(',')) return false;
      if (!r.number(out[static_cast<std::size_t>(3 * row + col)])) return false;
    }
    if (!r.eat(']')) return false;
  }
  return r.eat(']');
}

template <std::size_t N>
void copy_text(std::string_view s, std::array<char, N>& out) noexcept {
  const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
  std::memcpy(out.data(), s.data(), n);
  out[n] = '\0';
}

}  // namespace

Status parse_line(std::string_view line, Report& out) noexcept {
  Report rep;
  Reader r(line);
  if (!r.eat('{')) return Status::kBadData;
  // Fields present, to reject a "velocity" that lacks its velocity.
  bool have_vx = false, have_vy = false, have_vz = false, have_valid = false;
  bool have_x = false, have_y = false, have_z = false;
  std::string_view type;
  if (!r.eat('}')) {
    do {
      std::string_view key;
      if (!r.string(key) || !r.eat(':')) return Status::kBadData;
      bool ok = true;
      VelocityReport& v = rep.velocity;
      PositionLocalReport& p = rep.position;
      double tmp = 0.0;
      if (key == "type") {
        ok = r.string(type);
      } else if (key == "format") {
        std::string_view f;
        ok = r.string(f);
        if (ok) copy_text(f, rep.format);
      } else if (key == "vx") {
        ok = have_vx = r.number(v.velocity_mps[0]);
      } else if (key == "vy") {
        ok = have_vy = r.number(v.velocity_mps[1]);
      } else if (key == "vz") {
        ok = have_vz = r.number(v.velocity_mps[2]);
      } else if (key == "fom") {
        ok = r.number(v.fom_mps);
      } else if (key == "altitude") {
        ok = r.number(v.altitude_m);
      } else if (key == "time") {
        ok = r.number(v.time_ms);
      } else if (key == "covariance") {
        ok = covariance(r, v.covariance);
      } else if (key == "velocity_valid") {
        ok = have_valid = r.boolean(v.velocity_valid);
      } else if (key == "status") {
        ok = r.number(tmp) && tmp >= -1e6 && tmp <= 1e6;
        if (ok) v.status = p.status = static_cast<int32_t>(tmp);  // out of int range the cast is UB (fuzzing)
      } else if (key == "time_of_validity") {
        ok = integer64(r, v.time_of_validity_us);
      } else if (key == "time_of_transmission") {
        ok = integer64(r, v.time_of_transmission_us);
      } else if (key == "ts") {
        ok = r.number(p.ts_s);
      } else if (key == "x") {
        ok = have_x = r.number(p.position_m[0]);
      } else if (key == "y") {
        ok = have_y = r.number(p.position_m[1]);
      } else if (key == "z") {
        ok = have_z = r.number(p.position_m[2]);
      } else if (key == "std") {
        ok = r.number(p.std_m);
      } else if (key == "roll") {
        ok = r.number(p.attitude_deg[0]);
      } else if (key == "pitch") {
        ok = r.number(p.attitude_deg[1]);
      } else if (key == "yaw") {
        ok = r.number(p.attitude_deg[2]);
      } else if (key == "response_to") {
        std::string_view s;
        ok = r.string(s);
        if (ok) copy_text(s, rep.response.response_to);
      } else if (key == "success") {
        ok = r.boolean(rep.response.success);
      } else {
        ok = r.skip_value(1);  // transducers, error_message, result, unknown future fields
      }
      if (!ok) return Status::kBadData;
    } while (r.eat(','));
    if (!r.eat('}')) return Status::kBadData;
  }
  if (!r.at_end()) return Status::kBadData;
  if (type == "velocity") {
    if (!(have_vx && have_vy && have_vz && have_valid)) return Status::kBadData;
    rep.type = ReportType::kVelocity;
  } else if (type == "position_local") {
    if (!(have_x && have_y && have_z)) return Status::kBadData;
    rep.type = ReportType::kPositionLocal;
  } else if (type == "response") {
    rep.type = ReportType::kResponse;
  } else {
    rep.type = ReportType::kUnknown;
  }
  out = rep;
  return Status::kOk;
}

}  // namespace drivers::a50
