#pragma once
/// Strict, typed access to a TOML file with errors that name the file, the key, the value and the rule
/// broken. Used by every loader (vehicle, controllers, scenarios, hardware). Start-up code only: it allocates
/// and throws.
#include <Eigen/Core>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace firmware::config {

/// One line: "<file>: <key> = <value>: <rule>". Executables print it and exit with status 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws that line's ConfigError: "<where>: <key> = <value>: <rule>" (a loader's file, a command's name).
[[noreturn]] void fail_value(const std::string& where, const std::string& key, const std::string& value,
                             const std::string& rule);

/// Configuration files (TOML) are at most this big: a vehicle, hardware or scenario file is a few kB.
inline constexpr std::size_t kMaxConfigBytes = 1u << 20;

/// The bytes of an input file: a regular file only (a directory, FIFO or device is refused without waiting
/// on it) of at most max_bytes; otherwise a ConfigError naming the path and what is wrong.
[[nodiscard]] std::string read_input_file(const std::string& path, std::size_t max_bytes);

/// A number as the loaders' error messages show it ("%.6g").
[[nodiscard]] std::string format_number(double v);

class TomlDoc {
 public:
  /// Parse a file; a syntax error becomes a ConfigError naming the file, line and column.
  static TomlDoc load(const std::string& path);
  static TomlDoc parse(std::string_view text, std::string name);
  TomlDoc(TomlDoc&&) noexcept;
  TomlDoc& operator=(TomlDoc&&) noexcept;
  ~TomlDoc();

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] const toml::table& root() const noexcept { return *root_; }

  [[nodiscard]] bool has(std::string_view key) const;
  /// Number of elements of an array (e.g. an array of tables "thruster"); 0 when absent.
  [[nodiscard]] std::size_t array_size(std::string_view key) const;

  /// Required finite number (integers accepted).
  [[nodiscard]] double number(std::string_view key) const;
  [[nodiscard]] double number_or(std::string_view key, double fallback) const;
  [[nodiscard]] long long integer(std::string_view key) const;
  [[nodiscard]] long long integer_or(std::string_view key, long long fallback) const;
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback) const;
  [[nodiscard]] std::string string(std::string_view key) const;
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback) const;
  /// Required array of exactly `n` finite numbers.
  [[nodiscard]] Eigen::VectorXd vector(std::string_view key, int n) const;
  /// Array of finite numbers of any length.
  [[nodiscard]] std::vector<double> numbers(std::string_view key) const;
  /// A matrix as an array of rows, each `cols` long, `rows` of them.
  [[nodiscard]] Eigen::MatrixXd matrix(std::string_view key, int rows, int cols) const;
  template <int N>
  [[nodiscard]] Eigen::Matrix<double, N, 1> vec(std::string_view key) const {
    return vector(key, N);
  }

  /// Refuse keys of a table that the loader does not know (catches typos like `mas_kg`).
  void check_known(std::string_view table_key, std::initializer_list<std::string_view> known) const;

  /// Throw a ConfigError for `key` (its current value is printed, or "<missing>").
  [[noreturn]] void fail(std::string_view key, std::string_view rule) const;
  /// The value at key as TOML text, or "<missing>".
  [[nodiscard]] std::string value_text(std::string_view key) const;

 private:
  TomlDoc(std::unique_ptr<toml::table> root, std::string file);
  [[nodiscard]] const toml::node* node(std::string_view key) const;
  std::unique_ptr<toml::table> root_;
  std::string file_;
};

/// number_or(key, fallback), refused (naming the key) unless > 0, or >= 0.
[[nodiscard]] double positive_or(const TomlDoc& d, const std::string& key, double fallback);
[[nodiscard]] double non_negative_or(const TomlDoc& d, const std::string& key, double fallback);

/// Resolve a path written in a configuration file (a scenario, a controller): as given (absolute or relative
/// to the working directory), else relative to the file's folder and each of its parents (so
/// "firmware/config/x.toml" works from the repo root).
[[nodiscard]] std::string resolve_path(const std::string& path, const std::string& relative_to_file);

}  // namespace firmware::config
