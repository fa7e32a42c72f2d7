#include "firmware/configio/toml_doc.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

namespace firmware::config {

TomlDoc::TomlDoc(std::unique_ptr<toml::table> root, std::string file)
    : root_(std::move(root)), file_(std::move(file)) {}
TomlDoc::TomlDoc(TomlDoc&&) noexcept = default;
TomlDoc& TomlDoc::operator=(TomlDoc&&) noexcept = default;
TomlDoc::~TomlDoc() = default;

TomlDoc TomlDoc::parse(std::string_view text, std::string name) {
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

TomlDoc TomlDoc::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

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
  if (s.size() > 120) s = s.substr(0, 117) + "...";
  return s;
}

void TomlDoc::fail(std::string_view key, std::string_view rule) const {
  std::ostringstream os;
  os << file_ << ": " << key << " = " << value_text(key) << ": " << rule;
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

}  // namespace firmware::config
