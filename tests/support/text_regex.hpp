#pragma once
// Regular expressions for the tests' text edits and log scans, compiled in one unit (text_regex.cpp):
// std::regex costs each unit that instantiates it 4–8 s of compile CPU, in every build of the tests.
#include <cstddef>
#include <string>
#include <vector>

namespace rov_test {

struct RegexMatch {
  std::size_t position = 0;  ///< of the whole match in the text
  std::size_t length = 0;
  std::vector<std::string> groups;  ///< [0] the whole match, then each capture group
};

/// Every match of the ECMAScript `pattern` in `text`, in order.
[[nodiscard]] std::vector<RegexMatch> regex_find_all(const std::string& text, const std::string& pattern);

/// std::regex_replace: every match of `pattern` (only the first with first_only) replaced by `format` ($1…
/// allowed).
[[nodiscard]] std::string regex_replace(const std::string& text, const std::string& pattern,
                                        const std::string& format, bool first_only = false);

}  // namespace rov_test
