// PID controller files: the shipped ones load with the report's gains; bad files fail naming file, key,
// value.
#include <gtest/gtest.h>

#include <string>

#include "firmware/configio/pid_config.hpp"

namespace {

using firmware::config::ConfigError;
using firmware::config::parse_pid_config;
using firmware::config::PidType;
using firmware::config::TomlDoc;

const std::string kGood = R"(
[controller]
type = "pid_model_based"
[pid]
kp = [1, 1, 1.2, 0.3, 0.3, 0.3]
ki = [0.001, 0.001, 0.001, 0.001, 0.001, 0.001]
kd = [0, 0, 0, 0.3, 0.3, 0.3]
derivative_cutoff_hz = 5.0
integrator_limit = [20, 20, 20, 5, 5, 5]
lambda_per_s = [0.5, 0.5, 0.5, 1, 1, 1]
)";

std::string pid_error_of(const std::string& text) {
  try {
    (void)parse_pid_config(TomlDoc::parse(text, "c.toml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(PidConfig, ShippedFilesLoad) {
  const auto lin =
      firmware::config::load_pid_config(std::string(ROV_SOURCE_DIR) + "/firmware/config/pid_linear.toml");
  EXPECT_EQ(lin.type, PidType::kLinear);
  EXPECT_EQ(lin.gains.kp, (control::Vec6() << 3, 3, 3, 4, 4, 2).finished());
  EXPECT_EQ(lin.gains.ki, (control::Vec6() << 0.2, 0.2, 0.2, 0.3, 0.3, 0.1).finished());
  EXPECT_EQ(lin.gains.kd, (control::Vec6() << 2.5, 2.5, 0.5, 0.5, 1, 0.5).finished());
  EXPECT_EQ(lin.gains.derivative_source, control::DerivativeSource::kMeasurement);
  const auto mb = firmware::config::load_pid_config(std::string(ROV_SOURCE_DIR) +
                                                    "/firmware/config/pid_model_based.toml");
  EXPECT_EQ(mb.type, PidType::kModelBased);
  EXPECT_EQ(mb.gains.kp, (control::Vec6() << 1, 1, 1.2, 0.3, 0.3, 0.3).finished());
  EXPECT_EQ(mb.gains.ki, control::Vec6::Constant(0.001));
  EXPECT_EQ(mb.gains.kd, (control::Vec6() << 0, 0, 0, 0.3, 0.3, 0.3).finished());
  EXPECT_EQ(mb.lambda_per_s, control::Vec6::Constant(0.5));  // scalar form
}

TEST(PidConfig, VectorLambdaAndFormatRoundTrip) {
  const auto c = parse_pid_config(TomlDoc::parse(kGood, "c.toml"));
  EXPECT_EQ(c.lambda_per_s, (control::Vec6() << 0.5, 0.5, 0.5, 1, 1, 1).finished());
  const auto back =
      parse_pid_config(TomlDoc::parse(firmware::config::format_pid_config(c, "test\nheader"), "w"));
  EXPECT_EQ(back.type, c.type);
  EXPECT_EQ(back.gains.kp, c.gains.kp);
  EXPECT_EQ(back.gains.ki, c.gains.ki);
  EXPECT_EQ(back.gains.kd, c.gains.kd);
  EXPECT_EQ(back.gains.integrator_limit, c.gains.integrator_limit);
  EXPECT_EQ(back.gains.derivative_cutoff_hz, c.gains.derivative_cutoff_hz);
  EXPECT_EQ(back.lambda_per_s, c.lambda_per_s);
}

TEST(PidConfig, ErrorsNameFileKeyAndValue) {
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"kp = [1, 1, 1.2, 0.3, 0.3, 0.3]", "kp = [1, 1, 1.2, 0.3, 0.3]", "c.toml: pid.kp = [ 1, 1, 1.2,"},
      {"kd = [0, 0, 0, 0.3, 0.3, 0.3]", "kd = [0, 0, 0, -0.3, 0.3, 0.3]", "pid.kd"},
      {"type = \"pid_model_based\"", "type = \"pid\"", "c.toml: controller.type = 'pid': must be"},
      {"derivative_cutoff_hz = 5.0", "derivative_cutoff_hz = -1", "pid.derivative_cutoff_hz = -1"},
      {"derivative_cutoff_hz = 5.0", "derivative_cutof_hz = 5.0",
       "pid.derivative_cutof_hz = 5.0: unknown key"},
      {"integrator_limit = [20, 20, 20, 5, 5, 5]", "integrator_limit = [20, 20, 0, 5, 5, 5]",
       "pid.integrator_limit"},
      {"lambda_per_s = [0.5, 0.5, 0.5, 1, 1, 1]", "lambda_per_s = 0",
       "pid.lambda_per_s = 0: every element must be > 0"},
      {"lambda_per_s = [0.5, 0.5, 0.5, 1, 1, 1]", "", "pid.lambda_per_s = <missing>"},
      {"[pid]", "[pid]\nderivative_on = \"future\"", "pid.derivative_on = 'future'"},
      {"ki = [0.001, 0.001, 0.001, 0.001, 0.001, 0.001]", "ki = \"small\"", "pid.ki = 'small'"},
  };
  for (const Case& c : cases) {
    const std::string e = pid_error_of(replace(kGood, c.from, c.to));
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nexpected: " << c.expect;
  }
  // λ belongs to the model-based PID only.
  const std::string lin = replace(kGood, "type = \"pid_model_based\"", "type = \"pid_linear\"");
  EXPECT_NE(pid_error_of(lin).find("pid.lambda_per_s"), std::string::npos) << pid_error_of(lin);
  EXPECT_NE(pid_error_of("[controller]\ntype = \"pid_linear\"\n").find("[pid] is missing"),
            std::string::npos);
}

}  // namespace
