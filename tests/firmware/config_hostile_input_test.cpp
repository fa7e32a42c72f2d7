// Regression tests for hostile-input findings in the loaders (tests/fuzz, docs/fuzzing.md): each input here
// once escaped a loader as something other than a ConfigError naming the file and key.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/toml_doc.hpp"

namespace {

using firmware::config::ConfigError;
using firmware::config::parse_scenario;
using firmware::config::resolve_path;
using firmware::config::TomlDoc;

// A path component longer than NAME_MAX makes stat() fail with ENAMETOOLONG; the throwing
// std::filesystem::exists turned that into a std::filesystem_error instead of "file not found" for the key.
TEST(ConfigHostileInput, OverlongScenarioPathIsAConfigErrorNamingTheKey) {
  const std::string name(300, 'a');
  for (const char* key : {"vehicle", "controller"}) {
    const std::string toml = std::string("[scenario]\n") + key + " = \"" + name + ".toml\"\n";
    try {
      (void)parse_scenario(TomlDoc::parse(toml, "long.toml"));
      FAIL() << key << ": accepted";
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("long.toml: scenario."), std::string::npos) << msg;
      EXPECT_NE(msg.find(key), std::string::npos) << msg;
      EXPECT_NE(msg.find("file not found"), std::string::npos) << msg;
    }
  }
  EXPECT_EQ(resolve_path(name, "host_sim/scenarios/x.toml"), name);  // unresolved, no throw
}

// toml++'s formatter estimated an array's width with static_cast<size_t>(log10(|x|)): undefined for |x| <
// 0.1, so an error message quoting an array of small numbers (e.g. a damping vector) was UB. Arrays and
// tables are written by TomlDoc itself now, on one line.
TEST(ConfigHostileInput, ErrorQuotingAnArrayOfSmallNumbersIsWellDefined) {
  const TomlDoc doc = TomlDoc::parse(
      "a = [0.01, -0.002, 1e-300, 0.5]\nt = { x = [0.0625], y = \"s\" }\ne = []\n", "small.toml");
  EXPECT_EQ(doc.value_text("a"), "[ 0.01, -0.002, 1e-300, 0.5 ]");
  EXPECT_EQ(doc.value_text("t"), "{ x = [ 0.0625 ], y = 's' }");
  EXPECT_EQ(doc.value_text("e"), "[]");
  try {
    doc.fail("a", "must be positive");
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "small.toml: a = [ 0.01, -0.002, 1e-300, 0.5 ]: must be positive");
  }
}

// toml++ 3.3 reaches __builtin_unreachable() when it tests some non-ASCII code points for whitespace (U+00BA
// starting a line: found by tests/fuzz). TomlDoc refuses them outside comments, naming line, column and code
// point.
TEST(ConfigHostileInput, CharactersThatHitUndefinedBehaviourInTomlppAreRefusedOutsideComments) {
  for (const char* text :
       {"\xc2\xba = 1\n", "a = 1\n\xc2\xb5s = 2\n", "a = 1 \xc2\xb0\n", "\"k\xc3\xa9\" = 1\n",
        "s = \"60 \xc2\xb5s\"\n", "m = \"\"\"\\\n \xc2\xb5\"\"\"\n",
        // right after a backslash, in a multi-line and a single-line basic string (found by fuzz.scenario)
        "m = \"\"\"!\\\xd0\xbb\x0c\"\"\"\n", "s = \"\\\xc2\xb5\"\n"}) {
    try {
      (void)TomlDoc::parse(text, "u.toml");
      FAIL() << "accepted: " << text;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("u.toml:", 0), 0u) << msg;
      EXPECT_NE(msg.find("is accepted only in comments"), std::string::npos) << msg;
    }
  }
  try {
    (void)TomlDoc::parse("a = 1\n\xc2\xb5s = 2\n", "u.toml");
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "u.toml:2:1: character U+00B5 is accepted only in comments (write it as a \\u escape in "
                 "a basic string)");
  }
  // Comments (every shipped file's non-ASCII text), other code points and \u escapes are fine.
  const TomlDoc ok = TomlDoc::parse(
      "# 400 Hz \xe2\x86\x92 \xc2\xb5s \xc2\xb7 \xc2\xb0\na = \"\\u00b5s \xe2\x86\x92\" # \xc2\xba\nb = '#' "
      "\n",
      "ok.toml");
  EXPECT_EQ(ok.string("a"), "\xc2\xb5s \xe2\x86\x92");
  EXPECT_EQ(ok.string("b"), "#");
}

// toml++ 3.3's table-header parser asserts that the key starts with a bare-key character or a quote (`[.0`:
// found by tests/fuzz). With its checks compiled out (firmware/configio/tomlpp.hpp) it reports a syntax error
// naming line and column; headers, arrays of tables and arrays of arrays or inline tables in values are
// untouched.
TEST(ConfigHostileInput, ATableHeaderWhoseKeyStartsWithNoKeyCharacterIsRefused) {
  for (const char* text : {"[.0\nx = 1\n", "a = 1\n  [[ .b]]\n", "[=]\n", "[\xc2\xb5]\n", "[\r\n"}) {
    try {
      (void)TomlDoc::parse(text, "h.toml");
      FAIL() << "accepted: " << text;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("h.toml:", 0), 0u) << msg;
    }
  }
  try {
    (void)TomlDoc::parse("a = 1\n[ .0]\n", "h.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(
        e.what(),
        "h.toml:2:3: TOML syntax error: Error while parsing key: expected bare key starting character or "
        "string delimiter, saw '.'");
  }
  const TomlDoc ok = TomlDoc::parse(
      "x = [\n  [1, 2],\n  [ {a = 1} ],\n  [+1.0],\n]\n[ \"q.k\" ]\nv = 1\n[[ arr ]]\nw = 2\n[t] # [.0\ns = "
      "\"[.0\"\n",
      "ok.toml");
  EXPECT_EQ(ok.string("t.s"), "[.0");
}

// The inputs on which the fuzzers found toml++ 3.3's own assertions failing (tests/fuzz/corpus; the checks
// are compiled out in every build, firmware/configio/tomlpp.hpp): a syntax error naming the file, no abort.
TEST(ConfigHostileInput, InputsThatBrokeTomlppAssertionsAreSyntaxErrors) {
  for (const char* f : {"tests/fuzz/corpus/scenario/table_header_leading_dot.toml",
                        "tests/fuzz/corpus/scenario/value_starts_with_terminator.toml",
                        "tests/fuzz/corpus/config/table_header_leading_dot.toml"}) {
    const std::string path = std::string(ROV_SOURCE_DIR) + "/" + f;
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      (void)TomlDoc::parse(text, "c.toml");
      FAIL() << "accepted: " << f;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("c.toml:", 0), 0u) << e.what();
    }
  }
  try {
    (void)TomlDoc::parse("a = [1, 0[}\n", "v.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("v.toml:1:"), std::string::npos) << e.what();
  }
}

}  // namespace
