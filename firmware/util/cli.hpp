#pragma once
/// The command-line parser of the executables and rov-design's commands: a thin facade over CLI11
/// (header-only: 4-19 s of CPU more in each translation unit that includes it, docs/ci.md).
/// firmware/util/cli.cpp is the only unit that includes <CLI/CLI.hpp>; this header declares one non-template
/// overload per value type in use, so the parsing code of every type is compiled once. Help text, error
/// messages and exit codes are CLI11's own. Start-up only.
#include <cstddef>
#include <exception>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
class Option;
class Validator;
}  // namespace CLI

namespace firmware::cli {

class App;

/// A refused command line, or --help (exit code 0). App::exit prints what CLI11 prints for it and returns
/// CLI11's exit code.
class ParseError : public std::runtime_error {
 public:
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }

 protected:
  /// `cli11_error`: the CLI11 exception (CLI::Error) this stands for.
  ParseError(const std::string& what, int exit_code, std::exception_ptr cli11_error);

 private:
  friend class App;
  int exit_code_;
  std::exception_ptr cli11_error_;
};

/// A value refused after CLI11 parsed it (thrown by the program, e.g. from a subcommand's callback): printed
/// as "OPTION: WHY" like CLI11's own validation errors.
class ValidationError : public ParseError {
 public:
  ValidationError(const std::string& option, const std::string& why);
};

/// A check of an option's value: returns "" to accept, else why not. `description` is shown in the help.
class Validator {
 public:
  Validator(std::function<std::string(std::string&)> check, const std::string& description);

 private:
  friend class Option;
  friend Validator existing_file();
  friend Validator existing_directory();
  friend Validator range(int min, int max);
  friend Validator range(double min, double max);
  explicit Validator(std::shared_ptr<const CLI::Validator> v) : impl_(std::move(v)) {}
  std::shared_ptr<const CLI::Validator> impl_;
};

[[nodiscard]] Validator existing_file();       ///< CLI::ExistingFile
[[nodiscard]] Validator existing_directory();  ///< CLI::ExistingDirectory
[[nodiscard]] Validator range(int min, int max);
[[nodiscard]] Validator range(double min, double max);

/// One option of an App (owned by it). The setters return this for chaining, as CLI11's do.
class Option {
 public:
  explicit Option(CLI::Option* impl) : impl_(impl) {}
  Option* required();
  Option* check(const Validator& v);
  Option* capture_default_str();
  Option* expected(int n);
  Option* delimiter(char c);
  Option* allow_extra_args();

 private:
  CLI::Option* impl_;
};

/// A program's command line, or one of its subcommands (owned by the parent).
class App {
 public:
  explicit App(const std::string& description);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  Option* add_option(const std::string& name, std::string& v, const std::string& help = "");
  Option* add_option(const std::string& name, int& v, const std::string& help = "");
  Option* add_option(const std::string& name, std::size_t& v, const std::string& help = "");
  Option* add_option(const std::string& name, double& v, const std::string& help = "");
  Option* add_option(const std::string& name, std::optional<double>& v, const std::string& help = "");
  Option* add_option(const std::string& name, std::vector<std::string>& v, const std::string& help = "");
  Option* add_option(const std::string& name, std::vector<int>& v, const std::string& help = "");
  Option* add_option(const std::string& name, std::vector<double>& v, const std::string& help = "");
  Option* add_flag(const std::string& name, bool& v, const std::string& help = "");

  App* add_subcommand(const std::string& name, const std::string& description);
  /// Runs after a successful parse of this (sub)command; what it throws leaves parse() as it is.
  void callback(std::function<void()> f);
  void require_subcommand(int n);
  /// This subcommand was given on the command line.
  [[nodiscard]] bool parsed() const;
  explicit operator bool() const { return parsed(); }

  /// Throw ParseError for a refused command line or --help.
  void parse(int argc, const char* const* argv);
  /// `args` in command-line order, without the program name.
  void parse(const std::vector<std::string>& args);
  /// Prints e as CLI11 does (the help to `out`, an error to `err`), returns its exit code (0 for --help).
  int exit(const ParseError& e) const;
  int exit(const ParseError& e, std::ostream& out, std::ostream& err) const;

 private:
  explicit App(CLI::App* impl);  ///< a subcommand
  Option* keep(CLI::Option* o);
  std::unique_ptr<CLI::App> owned_;  ///< the top-level App's; a subcommand's is its parent's
  CLI::App* impl_;
  std::vector<std::unique_ptr<Option>> options_;
  std::vector<std::unique_ptr<App>> subcommands_;
};

}  // namespace firmware::cli
