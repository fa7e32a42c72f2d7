#include "tests/support/text_regex.hpp"

#include <regex>

namespace rov_test {

std::vector<RegexMatch> regex_find_all(const std::string& text, const std::string& pattern) {
  const std::regex re(pattern);
  std::vector<RegexMatch> out;
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
    RegexMatch m;
    m.position = static_cast<std::size_t>(it->position());
    m.length = static_cast<std::size_t>(it->length());
    for (std::size_t g = 0; g < it->size(); ++g) m.groups.push_back((*it)[static_cast<int>(g)].str());
    out.push_back(std::move(m));
  }
  return out;
}

std::string regex_replace(const std::string& text, const std::string& pattern, const std::string& format,
                          bool first_only) {
  return std::regex_replace(
      text, std::regex(pattern), format,
      first_only ? std::regex_constants::format_first_only : std::regex_constants::format_default);
}

}  // namespace rov_test
