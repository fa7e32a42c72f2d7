#include "firmware/configio/toml_doc.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include "firmware/configio/tomlpp.hpp"

namespace firmware::config {

TomlDoc::TomlDoc(std::unique_ptr<toml::table> root, std::string file)
    : root_(std::move(root)), file_(std::move(file)) {}
TomlDoc::TomlDoc(TomlDoc&&) noexcept = default;
TomlDoc& TomlDoc::operator=(TomlDoc&&) noexcept = default;
TomlDoc::~TomlDoc() = default;

namespace {
// toml++ 3.3 (Debian 12) reaches __builtin_unreachable() in is_non_ascii_horizontal_whitespace() for some code
// points (U+00A1…U+0499, most of U+2C5E…U+3057, U+FB26…U+FEFE) wherever it tests for whitespace: between
// tokens, in keys, in multi-line strings. Undefined behaviour, found by tests/fuzz. This mirrors that function's
// branches exactly and says whether it would fall through.
bool tomlpp_unreachable_for(char32_t c) {
  if (c < 0xA0 || c > 0xFEFF || c == 0xA0 || c == 0x3000 || c == 0xFEFF) return false;
  const uint64_t child = (static_cast<uint64_t>(c) - 0xA0u) / 0x3FAu;
  return ((1ull << child) & 0x7FFFFFFFFFFFF75Eull) == 0 && child != 0x05 && child != 0x07;
}

// Comments never reach that test (every shipped file has its non-ASCII text in comments), so such characters are
// accepted there and refused anywhere else with an error naming line and column; TOML allows non-ASCII only in
// strings and comments, and a basic string can still hold them as a \uXXXX escape.
void refuse_tomlpp_unsafe(std::string_view t, const std::string& name) {
  enum class In { kCode, kComment, kBasic, kLiteral, kMlBasic, kMlLiteral } in = In::kCode;
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto b = static_cast<unsigned char>(t[i]);
    if (b == '\n') {
      ++line;
      line_start = i + 1;
      if (in == In::kComment || in == In::kBasic || in == In::kLiteral) in = In::kCode;
      continue;
    }
    if (in == In::kComment) continue;
    if (b >= 0x80) {
      const int n = b >= 0xF0 ? 3 : b >= 0xE0 ? 2 : b >= 0xC0 ? 1 : 0;
      char32_t c = n == 3 ? (b & 0x07u) : n == 2 ? (b & 0x0Fu) : (b & 0x1Fu);
      if (n == 0 || i + static_cast<std::size_t>(n) >= t.size()) continue;  // malformed: toml++ reports it
      for (int k = 1; k <= n; ++k) c = (c << 6) | (static_cast<unsigned char>(t[i + k]) & 0x3Fu);
      if (tomlpp_unreachable_for(c)) {
        char cp[16];
        std::snprintf(cp, sizeof cp, "U+%04X", static_cast<unsigned>(c));
        throw ConfigError(name + ":" + std::to_string(line) + ":" + std::to_string(i - line_start + 1) +
                          ": character " + cp +
                          " is accepted only in comments (write it as a \\u escape in a basic string)");
      }
      i += static_cast<std::size_t>(n);
      continue;
    }
    const auto next = [&](std::size_t k) { return i + k < t.size() ? t[i + k] : '\0'; };
    switch (in) {
      case In::kCode:
        if (b == '#') in = In::kComment;
        else if (b == '"') in = next(1) == '"' && next(2) == '"' ? (i += 2, In::kMlBasic) : In::kBasic;
        else if (b == '\'') in = next(1) == '\'' && next(2) == '\'' ? (i += 2, In::kMlLiteral) : In::kLiteral;
        break;
      case In::kBasic:
      case In::kMlBasic:
        // The escaped byte cannot close the string; a non-ASCII one is not skipped but checked (toml++ tests
        // what follows a backslash for whitespace: a line-ending backslash).
        if (b == '\\') {
          if (static_cast<unsigned char>(next(1)) < 0x80) ++i;
        }
        else if (b == '"' && (in == In::kBasic || (next(1) == '"' && next(2) == '"'))) {
          if (in == In::kMlBasic) i += 2;
          in = In::kCode;
        }
        break;
      case In::kLiteral:
      case In::kMlLiteral:
        if (b == '\'' && (in == In::kLiteral || (next(1) == '\'' && next(2) == '\''))) {
          if (in == In::kMlLiteral) i += 2;
          in = In::kCode;
        }
        break;
      case In::kComment:
        break;
    }
  }
}
}  // namespace

TomlDoc TomlDoc::parse(std::string_view text, std::string name) {
  refuse_tomlpp_unsafe(text, name);
  try {
    auto tbl = std::make_unique<toml::table>(toml::parse(text, std::string_view(name)));
    return TomlDoc(std::move(tbl), std::move(name));
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << e.description();
    throw ConfigError(os.str());
  }
}

void fail_value(const std::string& where, const std::string& key, const std::string& value,
                const std::string& rule) {
  throw ConfigError(where + ": " + key + " = " + value + ": " + rule);
}

std::string format_number(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; fstat then refuses it with everything else that is
  // not a regular file (a directory, /dev/zero, a socket).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw ConfigError(path + ": cannot open file (" + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw ConfigError(path + ": cannot read file (" + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    throw ConfigError(path + ": is " + kind + "; an input file must be a regular file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    throw ConfigError(path + ": is " + std::to_string(st.st_size) + " bytes; input files of this kind are at most " +
                      std::to_string(max_bytes) + " bytes");
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  // A file that grows while it is read is cut at its size at fstat: never more than max_bytes.
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ConfigError(path + ": cannot read file (" + std::strerror(errno) + ")");
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

TomlDoc TomlDoc::load(const std::string& path) { return parse(read_input_file(path, kMaxConfigBytes), path); }

const toml::node* TomlDoc::node(std::string_view key) const {
  return root_->at_path(key).node();
}

bool TomlDoc::has(std::string_view key) const { return node(key) != nullptr; }

std::size_t TomlDoc::array_size(std::string_view key) const {
  const toml::node* n = node(key);
  if (n == nullptr) return 0;
  if (const auto* a = n->as_array()) return a->size();
  fail(key, "must be an array");
}

namespace {
// Arrays and tables are written here, not by toml++'s formatter: its line-width estimate casts log10(|x|) to
// size_t, undefined behaviour for any |x| < 0.1 in an array (UBSan, found by tests/fuzz). Scalars as toml++.
void write_node(std::ostream& os, const toml::node& n) {
  if (const auto* a = n.as_array()) {
    os << '[';
    for (std::size_t i = 0; i < a->size(); ++i) {
      os << (i == 0 ? " " : ", ");
      write_node(os, *a->get(i));
    }
    os << (a->empty() ? "]" : " ]");
  } else if (const auto* t = n.as_table()) {
    os << '{';
    bool first = true;
    for (const auto& [k, v] : *t) {
      os << (first ? " " : ", ") << k.str() << " = ";
      write_node(os, v);
      first = false;
    }
    os << (first ? "}" : " }");
  } else {
    n.visit([&](auto&& v) { os << v; });
  }
}
}  // namespace

std::string TomlDoc::value_text(std::string_view key) const {
  const toml::node* n = node(key);
  if (n == nullptr) return "<missing>";
  std::ostringstream os;
  write_node(os, *n);
  std::string s = os.str();
  for (char& c : s)
    if (c == '\n') c = ' ';
  if (s.size() > 120) {  // in place: GCC 12 misreports substr(…) + "…" under -Warray-bounds (bug 105651)
    s.resize(117);
    s += "...";
  }
  return s;
}

void TomlDoc::fail(std::string_view key, std::string_view rule) const {
  std::ostringstream os;
  // A key is cut like a value: a hostile file's megabyte-long key is not echoed whole.
  const std::string_view shown = key.size() > 80 ? key.substr(0, 77) : key;
  os << file_ << ": " << shown << (shown.size() < key.size() ? "..." : "") << " = " << value_text(key) << ": "
     << rule;
  throw ConfigError(os.str());
}

namespace {
std::optional<double> as_number(const toml::node* n) {
  if (n == nullptr) return std::nullopt;
  if (auto v = n->value_exact<double>()) return *v;
  if (auto i = n->value_exact<int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}
}  // namespace

double TomlDoc::number(std::string_view key) const {
  const toml::node* n = node(key);
  if (n == nullptr) fail(key, "required key is missing");
  const auto v = as_number(n);
  if (!v) fail(key, "must be a number");
  if (!std::isfinite(*v)) fail(key, "must be finite");
  return *v;
}

double TomlDoc::number_or(std::string_view key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

long long TomlDoc::integer(std::string_view key) const {
  const toml::node* n = node(key);
  if (n == nullptr) fail(key, "required key is missing");
  if (auto i = n->value_exact<int64_t>()) return *i;
  fail(key, "must be an integer");
}

long long TomlDoc::integer_or(std::string_view key, long long fallback) const {
  return has(key) ? integer(key) : fallback;
}

bool TomlDoc::boolean_or(std::string_view key, bool fallback) const {
  const toml::node* n = node(key);
  if (n == nullptr) return fallback;
  if (auto b = n->value_exact<bool>()) return *b;
  fail(key, "must be true or false");
}

std::string TomlDoc::string(std::string_view key) const {
  const toml::node* n = node(key);
  if (n == nullptr) fail(key, "required key is missing");
  if (auto s = n->value_exact<std::string>()) return *s;
  fail(key, "must be a string");
}

std::string TomlDoc::string_or(std::string_view key, std::string fallback) const {
  return has(key) ? string(key) : std::move(fallback);
}

std::vector<double> TomlDoc::numbers(std::string_view key) const {
  const toml::node* n = node(key);
  if (n == nullptr) fail(key, "required key is missing");
  const auto* a = n->as_array();
  if (a == nullptr) fail(key, "must be an array of numbers");
  std::vector<double> out;
  out.reserve(a->size());
  for (const auto& el : *a) {
    const auto v = as_number(&el);
    if (!v) fail(key, "every element must be a number");
    if (!std::isfinite(*v)) fail(key, "every element must be finite");
    out.push_back(*v);
  }
  return out;
}

Eigen::VectorXd TomlDoc::vector(std::string_view key, int n) const {
  const std::vector<double> v = numbers(key);
  if (static_cast<int>(v.size()) != n)
    fail(key, "must have " + std::to_string(n) + " elements, has " + std::to_string(v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

Eigen::MatrixXd TomlDoc::matrix(std::string_view key, int rows, int cols) const {
  const toml::node* n = node(key);
  if (n == nullptr) fail(key, "required key is missing");
  const auto* a = n->as_array();
  if (a == nullptr || static_cast<int>(a->size()) != rows)
    fail(key, "must be an array of " + std::to_string(rows) + " rows");
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const auto* row = (*a)[static_cast<std::size_t>(r)].as_array();
    if (row == nullptr || static_cast<int>(row->size()) != cols)
      fail(key, "row " + std::to_string(r) + " must have " + std::to_string(cols) + " numbers");
    for (int c = 0; c < cols; ++c) {
      const auto v = as_number(row->get(static_cast<std::size_t>(c)));
      if (!v || !std::isfinite(*v)) fail(key, "row " + std::to_string(r) + " must hold finite numbers");
      m(r, c) = *v;
    }
  }
  return m;
}

void TomlDoc::check_known(std::string_view table_key, std::initializer_list<std::string_view> known) const {
  const toml::node* n = table_key.empty() ? root_.get() : node(table_key);
  if (n == nullptr) return;
  const auto* t = n->as_table();
  if (t == nullptr) fail(table_key, "must be a table");
  for (const auto& [k, v] : *t) {
    bool ok = false;
    for (auto kn : known) ok = ok || (k.str() == kn);
    if (!ok) {
      const std::string full = table_key.empty() ? std::string(k.str()) : std::string(table_key) + "." + std::string(k.str());
      std::string list;
      for (auto kn : known) list += (list.empty() ? "" : ", ") + std::string(kn);
      fail(full, "unknown key (known here: " + list + ")");
    }
  }
}

double positive_or(const TomlDoc& d, const std::string& key, double fallback) {
  const double v = d.number_or(key, fallback);
  if (!(v > 0)) d.fail(key, "must be > 0");
  return v;
}

double non_negative_or(const TomlDoc& d, const std::string& key, double fallback) {
  const double v = d.number_or(key, fallback);
  if (!(v >= 0)) d.fail(key, "must be >= 0");
  return v;
}

std::string resolve_path(const std::string& path, const std::string& relative_to_file) {
  if (path.empty()) return path;
  // error_code overloads: a name the OS refuses (ENAMETOOLONG, EACCES, ...) counts as not found here, so the
  // caller's error names the key instead of a std::filesystem_error escaping the loader.
  std::error_code ec;
  const std::filesystem::path p(path);
  if (p.is_absolute() || std::filesystem::exists(p, ec)) return path;
  std::filesystem::path dir = std::filesystem::absolute(std::filesystem::path(relative_to_file), ec).parent_path();
  for (int i = 0; i < 8 && !dir.empty(); ++i) {
    if (std::filesystem::exists(dir / p, ec)) return (dir / p).lexically_normal().string();
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  return path;  // the caller's open fails and names it
}

}  // namespace firmware::config
