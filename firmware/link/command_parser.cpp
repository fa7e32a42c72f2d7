#include "firmware/link/command_parser.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>

namespace firmware::link {

const char* reason_name(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::kNone:
      return "none";
    case RejectReason::kOversized:
      return "oversized";
    case RejectReason::kSyntax:
      return "syntax";
    case RejectReason::kNotObject:
      return "not_object";
    case RejectReason::kTrailingGarbage:
      return "trailing_garbage";
    case RejectReason::kNesting:
      return "nesting";
    case RejectReason::kDuplicateKey:
      return "duplicate_key";
    case RejectReason::kUnknownType:
      return "unknown_type";
    case RejectReason::kUnknownField:
      return "unknown_field";
    case RejectReason::kMissingField:
      return "missing_field";
    case RejectReason::kWrongType:
      return "wrong_type";
    case RejectReason::kWrongLength:
      return "wrong_length";
    case RejectReason::kNonFinite:
      return "non_finite";
    case RejectReason::kBadValue:
      return "bad_value";
    case RejectReason::kEnvelope:
      return "envelope";
    case RejectReason::kCount:
      break;
  }
  return "?";
}

const char* type_name(CommandType t) noexcept {
  switch (t) {
    case CommandType::kHeartbeat:
      return "heartbeat";
    case CommandType::kArm:
      return "arm";
    case CommandType::kDisarm:
      return "disarm";
    case CommandType::kSetpoint:
      return "setpoint";
    case CommandType::kMode:
      return "mode";
  }
  return "?";
}

uint64_t CommandParser::rejected_total() const noexcept {
  uint64_t n = 0;
  for (uint64_t c : rejected_) n += c;
  return n;
}

ParseResult CommandParser::parse(std::string_view datagram, Command& out) noexcept {
  const ParseResult r = parse_impl(datagram, out);
  if (r.ok())
    ++accepted_;
  else
    ++rejected_[static_cast<std::size_t>(r.reason)];
  return r;
}

namespace {

// Longest string value or key we keep; longer ones cannot match anything in the schema.
constexpr std::size_t kMaxString = 32;

struct Str {
  char b[kMaxString + 1]{};
  std::size_t n = 0;
  bool truncated = false;
  [[nodiscard]] bool is(std::string_view s) const noexcept {
    return !truncated && std::string_view(b, n) == s;
  }
};

enum class Field : uint8_t { kType, kSeq, kEta, kNu, kMode, kUnknown };
constexpr const char* kFieldNames[] = {"type", "seq", "eta_d", "nu_d", "mode"};

class Reader {
 public:
  explicit Reader(std::string_view s) noexcept : p_(s.data()), end_(s.data() + s.size()) {}

  void skip_ws() noexcept {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
  }
  [[nodiscard]] bool at_end() const noexcept { return p_ >= end_; }
  [[nodiscard]] char peek() const noexcept { return p_ < end_ ? *p_ : '\0'; }
  bool eat(char c) noexcept {
    skip_ws();
    if (p_ < end_ && *p_ == c) {
      ++p_;
      return true;
    }
    return false;
  }

  /// A JSON string at p_ (after the quote check). Escapes are decoded; \u above 0x7f becomes a byte no schema
  /// name contains (0x7f), so such strings never match.
  bool string(Str& s) noexcept {
    if (peek() != '"') return false;
    ++p_;
    while (p_ < end_) {
      char c = *p_++;
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return false;  // raw control characters are not JSON
      if (c == '\\') {
        if (p_ >= end_) return false;
        const char e = *p_++;
        switch (e) {
          case '"':
            c = '"';
            break;
          case '\\':
            c = '\\';
            break;
          case '/':
            c = '/';
            break;
          case 'b':
            c = '\b';
            break;
          case 'f':
            c = '\f';
            break;
          case 'n':
            c = '\n';
            break;
          case 'r':
            c = '\r';
            break;
          case 't':
            c = '\t';
            break;
          case 'u': {
            if (end_ - p_ < 4) return false;
            unsigned v = 0;
            for (int i = 0; i < 4; ++i) {
              const char h = *p_++;
              v <<= 4;
              if (h >= '0' && h <= '9')
                v |= static_cast<unsigned>(h - '0');
              else if (h >= 'a' && h <= 'f')
                v |= static_cast<unsigned>(h - 'a' + 10);
              else if (h >= 'A' && h <= 'F')
                v |= static_cast<unsigned>(h - 'A' + 10);
              else
                return false;
            }
            c = v < 0x80 ? static_cast<char>(v) : '\x7f';
            break;
          }
          default:
            return false;
        }
      }
      if (s.n < kMaxString)
        s.b[s.n++] = c;
      else
        s.truncated = true;
    }
    return false;  // unterminated
  }

  /// A JSON number token (strict grammar) at p_. On success [tok, tok_n) is the token; `integral` says it has
  /// no fraction or exponent; `magnitude` estimates the decimal exponent of the value (overflow vs
  /// underflow).
  bool number_token(const char*& tok, std::size_t& tok_n, bool& integral, long& magnitude) noexcept {
    const char* s = p_;
    const char* q = p_;
    integral = true;
    if (q < end_ && *q == '-') ++q;
    if (q >= end_ || *q < '0' || *q > '9') return false;
    long int_digits = 0;  // significant integer digits
    long lead_frac_zeros = 0;
    bool nonzero_int = false;
    if (*q == '0') {
      ++q;
    } else {
      while (q < end_ && *q >= '0' && *q <= '9') {
        ++q;
        ++int_digits;
        nonzero_int = true;
      }
    }
    if (q < end_ && *q == '.') {
      integral = false;
      ++q;
      if (q >= end_ || *q < '0' || *q > '9') return false;
      bool seen_nonzero = false;
      while (q < end_ && *q >= '0' && *q <= '9') {
        if (*q != '0') seen_nonzero = true;
        if (!seen_nonzero) ++lead_frac_zeros;
        ++q;
      }
    }
    long exp = 0;
    if (q < end_ && (*q == 'e' || *q == 'E')) {
      integral = false;
      ++q;
      bool neg = false;
      if (q < end_ && (*q == '+' || *q == '-')) neg = *q++ == '-';
      if (q >= end_ || *q < '0' || *q > '9') return false;
      while (q < end_ && *q >= '0' && *q <= '9') {
        if (exp < 100000) exp = exp * 10 + (*q - '0');
        ++q;
      }
      if (neg) exp = -exp;
    }
    magnitude = (nonzero_int ? int_digits : -lead_frac_zeros) + exp;
    tok = s;
    tok_n = static_cast<std::size_t>(q - s);
    p_ = q;
    return true;
  }

  /// True when the bytes at p_ start a NaN/Infinity spelling (not JSON; reported as non-finite, not as
  /// syntax).
  [[nodiscard]] bool at_non_finite_literal() const noexcept {
    const char* q = p_;
    if (q < end_ && (*q == '-' || *q == '+')) ++q;
    const auto rest = std::string_view(q, static_cast<std::size_t>(end_ - q));
    return rest.starts_with("NaN") || rest.starts_with("nan") || rest.starts_with("Infinity") ||
           rest.starts_with("inf") || rest.starts_with("Inf");
  }

  /// Skips a literal true/false/null; false when none is at p_.
  bool literal() noexcept {
    for (std::string_view lit :
         {std::string_view("true"), std::string_view("false"), std::string_view("null")}) {
      if (static_cast<std::size_t>(end_ - p_) >= lit.size() && std::string_view(p_, lit.size()) == lit) {
        p_ += lit.size();
        return true;
      }
    }
    return false;
  }

 private:
  const char* p_;
  const char* end_;
};

struct Parsed {
  bool seen[5]{};
  Str type;
  Str mode;
  int64_t seq = 0;
  std::array<double, 6> eta{};
  std::array<double, 6> nu{};
};

ParseResult fail(RejectReason r, const char* field = "") noexcept {
  return ParseResult{r, field};
}

/// One number value (finite double) at the reader.
ParseResult read_double(Reader& rd, double& v, const char* field) noexcept {
  rd.skip_ws();
  if (rd.at_non_finite_literal()) return fail(RejectReason::kNonFinite, field);
  const char c = rd.peek();
  if (c == '{' || c == '[') return fail(RejectReason::kNesting, field);
  if (c == '"' || c == 't' || c == 'f' || c == 'n') return fail(RejectReason::kWrongType, field);
  const char* tok = nullptr;
  std::size_t n = 0;
  bool integral = false;
  long magnitude = 0;
  if (!rd.number_token(tok, n, integral, magnitude)) return fail(RejectReason::kSyntax, field);
  const auto res = std::from_chars(tok, tok + n, v);
  if (res.ec == std::errc::result_out_of_range) {
    if (magnitude > 0) return fail(RejectReason::kNonFinite, field);  // overflow: 1e999
    v = tok[0] == '-' ? -0.0 : 0.0;                                   // underflow: 1e-999 is zero
  } else if (res.ec != std::errc() || res.ptr != tok + n) {
    return fail(RejectReason::kSyntax, field);
  }
  if (!std::isfinite(v)) return fail(RejectReason::kNonFinite, field);
  return {};
}

ParseResult read_vec6(Reader& rd, std::array<double, 6>& out, const char* field) noexcept {
  rd.skip_ws();
  const char c = rd.peek();
  if (c == '{') return fail(RejectReason::kNesting, field);
  if (c != '[') return fail(RejectReason::kWrongType, field);
  rd.eat('[');
  std::size_t n = 0;
  if (rd.eat(']')) return fail(RejectReason::kWrongLength, field);
  for (;;) {
    double v = 0.0;
    const ParseResult r = read_double(rd, v, field);
    if (!r.ok()) return r;
    if (n < out.size()) out[n] = v;
    ++n;
    if (rd.eat(',')) continue;
    if (rd.eat(']')) break;
    return fail(RejectReason::kSyntax, field);
  }
  if (n != out.size()) return fail(RejectReason::kWrongLength, field);
  return {};
}

ParseResult read_string(Reader& rd, Str& s, const char* field) noexcept {
  rd.skip_ws();
  const char c = rd.peek();
  if (c == '{' || c == '[') return fail(RejectReason::kNesting, field);
  if (c != '"') {
    if (rd.at_non_finite_literal() || c == '-' || (c >= '0' && c <= '9') || c == 't' || c == 'f' || c == 'n')
      return fail(RejectReason::kWrongType, field);
    return fail(RejectReason::kSyntax, field);
  }
  if (!rd.string(s)) return fail(RejectReason::kSyntax, field);
  return {};
}

ParseResult read_seq(Reader& rd, int64_t& seq, const char* field) noexcept {
  rd.skip_ws();
  if (rd.at_non_finite_literal()) return fail(RejectReason::kNonFinite, field);
  const char c = rd.peek();
  if (c == '{' || c == '[') return fail(RejectReason::kNesting, field);
  if (c == '"' || c == 't' || c == 'f' || c == 'n') return fail(RejectReason::kWrongType, field);
  const char* tok = nullptr;
  std::size_t n = 0;
  bool integral = false;
  long magnitude = 0;
  if (!rd.number_token(tok, n, integral, magnitude)) return fail(RejectReason::kSyntax, field);
  if (!integral) return fail(RejectReason::kWrongType, field);
  const auto res = std::from_chars(tok, tok + n, seq);
  if (res.ec != std::errc() || res.ptr != tok + n || seq < 0) return fail(RejectReason::kBadValue, field);
  return {};
}

/// Schema key of a parsed key; an unknown key is reported before its value is read.
Field field_of(const Str& k) noexcept {
  for (std::size_t i = 0; i < 5; ++i)
    if (k.is(kFieldNames[i])) return static_cast<Field>(i);
  return Field::kUnknown;
}

}  // namespace

ParseResult CommandParser::parse_impl(std::string_view d, Command& out) noexcept {
  if (d.size() > kMaxDatagramBytes) return fail(RejectReason::kOversized);
  Reader rd(d);
  rd.skip_ws();
  if (rd.at_end()) return fail(RejectReason::kSyntax);
  if (rd.peek() != '{') {
    const char c = rd.peek();
    if (c == '[' || c == '"' || c == '-' || (c >= '0' && c <= '9') || rd.literal())
      return fail(RejectReason::kNotObject);
    return fail(RejectReason::kSyntax);
  }
  rd.eat('{');
  Parsed p;
  if (!rd.eat('}')) {
    for (;;) {
      rd.skip_ws();
      Str key;
      if (!rd.string(key)) return fail(RejectReason::kSyntax);
      if (!rd.eat(':')) return fail(RejectReason::kSyntax);
      const Field f = field_of(key);
      if (f == Field::kUnknown) {
        std::memcpy(unknown_key_, key.b, key.n);
        unknown_key_[key.n] = '\0';
        return fail(RejectReason::kUnknownField, unknown_key_);
      }
      const auto fi = static_cast<std::size_t>(f);
      const char* name = kFieldNames[fi];
      if (p.seen[fi]) return fail(RejectReason::kDuplicateKey, name);
      p.seen[fi] = true;
      ParseResult r;
      switch (f) {
        case Field::kType:
          r = read_string(rd, p.type, name);
          break;
        case Field::kMode:
          r = read_string(rd, p.mode, name);
          break;
        case Field::kSeq:
          r = read_seq(rd, p.seq, name);
          break;
        case Field::kEta:
          r = read_vec6(rd, p.eta, name);
          break;
        case Field::kNu:
          r = read_vec6(rd, p.nu, name);
          break;
        case Field::kUnknown:
          break;
      }
      if (!r.ok()) return r;
      if (rd.eat(',')) continue;
      if (rd.eat('}')) break;
      return fail(RejectReason::kSyntax, name);
    }
  }
  // One message per datagram: only whitespace (the terminating newline) may follow.
  rd.skip_ws();
  if (!rd.at_end()) return fail(RejectReason::kTrailingGarbage);

  const auto seen = [&](Field f) { return p.seen[static_cast<std::size_t>(f)]; };
  if (!seen(Field::kType)) return fail(RejectReason::kMissingField, "type");
  Command c;
  if (p.type.is("heartbeat"))
    c.type = CommandType::kHeartbeat;
  else if (p.type.is("arm"))
    c.type = CommandType::kArm;
  else if (p.type.is("disarm"))
    c.type = CommandType::kDisarm;
  else if (p.type.is("setpoint"))
    c.type = CommandType::kSetpoint;
  else if (p.type.is("mode"))
    c.type = CommandType::kMode;
  else
    return fail(RejectReason::kUnknownType, "type");

  // Fields a type does not have are errors, not ignored: a typo must not pass silently.
  const bool is_sp = c.type == CommandType::kSetpoint;
  const bool is_mode = c.type == CommandType::kMode;
  if (!is_sp && seen(Field::kEta)) return fail(RejectReason::kUnknownField, "eta_d");
  if (!is_sp && seen(Field::kNu)) return fail(RejectReason::kUnknownField, "nu_d");
  if (!is_mode && seen(Field::kMode)) return fail(RejectReason::kUnknownField, "mode");
  if (is_sp) {
    if (!seen(Field::kEta)) return fail(RejectReason::kMissingField, "eta_d");
    c.eta_d = p.eta;
    c.has_nu_d = seen(Field::kNu);
    if (c.has_nu_d) c.nu_d = p.nu;
  }
  if (is_mode) {
    if (!seen(Field::kMode)) return fail(RejectReason::kMissingField, "mode");
    if (p.mode.truncated || !flight_mode_from_name(std::string_view(p.mode.b, p.mode.n), c.mode))
      return fail(RejectReason::kBadValue, "mode");
  }
  c.has_seq = seen(Field::kSeq);
  c.seq = p.seq;
  out = c;
  return {};
}

}  // namespace firmware::link
