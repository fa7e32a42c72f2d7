// The only translation unit that includes CLI11 (firmware/util/cli.hpp says why).
#include "firmware/util/cli.hpp"

#include <CLI/CLI.hpp>

namespace firmware::cli {

ParseError::ParseError(const std::string& what, int exit_code, std::exception_ptr cli11_error)
    : std::runtime_error(what), exit_code_(exit_code), cli11_error_(std::move(cli11_error)) {}

ValidationError::ValidationError(const std::string& option, const std::string& why)
    : ParseError(CLI::ValidationError(option, why).what(), static_cast<int>(CLI::ExitCodes::ValidationError),
                 std::make_exception_ptr(CLI::ValidationError(option, why))) {}

Validator::Validator(std::function<std::string(std::string&)> check, const std::string& description)
    : impl_(std::make_shared<const CLI::Validator>(std::move(check), description)) {}

Validator existing_file() {
  return Validator(std::make_shared<const CLI::Validator>(CLI::ExistingFile));
}
Validator existing_directory() {
  return Validator(std::make_shared<const CLI::Validator>(CLI::ExistingDirectory));
}
Validator range(int min, int max) {
  return Validator(std::make_shared<const CLI::Validator>(CLI::Range(min, max)));
}
Validator range(double min, double max) {
  return Validator(std::make_shared<const CLI::Validator>(CLI::Range(min, max)));
}

Option* Option::required() {
  impl_->required();
  return this;
}
Option* Option::check(const Validator& v) {
  impl_->check(*v.impl_);
  return this;
}
Option* Option::capture_default_str() {
  impl_->capture_default_str();
  return this;
}
Option* Option::expected(int n) {
  impl_->expected(n);
  return this;
}
Option* Option::delimiter(char c) {
  impl_->delimiter(c);
  return this;
}
Option* Option::allow_extra_args() {
  impl_->allow_extra_args();
  return this;
}

App::App(const std::string& description)
    : owned_(std::make_unique<CLI::App>(description)), impl_(owned_.get()) {}
App::App(CLI::App* impl) : impl_(impl) {}
App::~App() = default;

Option* App::keep(CLI::Option* o) {
  return options_.emplace_back(std::make_unique<Option>(o)).get();
}

Option* App::add_option(const std::string& name, std::string& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, int& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, std::size_t& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, double& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, std::optional<double>& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, std::vector<std::string>& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, std::vector<int>& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_option(const std::string& name, std::vector<double>& v, const std::string& help) {
  return keep(impl_->add_option(name, v, help));
}
Option* App::add_flag(const std::string& name, bool& v, const std::string& help) {
  return keep(impl_->add_flag(name, v, help));
}

App* App::add_subcommand(const std::string& name, const std::string& description) {
  return subcommands_.emplace_back(new App(impl_->add_subcommand(name, description))).get();
}
void App::callback(std::function<void()> f) {
  impl_->callback(std::move(f));
}
void App::require_subcommand(int n) {
  impl_->require_subcommand(n);
}
bool App::parsed() const {
  return impl_->parsed();
}

void App::parse(int argc, const char* const* argv) {
  try {
    impl_->parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    throw ParseError(e.what(), e.get_exit_code(), std::current_exception());
  }
}

void App::parse(const std::vector<std::string>& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes the arguments last first
  try {
    impl_->parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw ParseError(e.what(), e.get_exit_code(), std::current_exception());
  }
}

int App::exit(const ParseError& e) const {
  return exit(e, std::cout, std::cerr);
}

int App::exit(const ParseError& e, std::ostream& out, std::ostream& err) const {
  try {
    std::rethrow_exception(e.cli11_error_);
  } catch (const CLI::Error& original) {
    return impl_->exit(original, out, err);
  }
}

}  // namespace firmware::cli
