// The parameter table, its checks, the store both threads share, the parameters file and the bindings to the
// configuration (docs/pilot.md, "Parameters").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "firmware/configio/params_file.hpp"
#include "firmware/configio/toml_doc.hpp"
#include "firmware/link/params.hpp"
#include "firmware/vehicle/run_vehicle.hpp"

namespace {

using firmware::link::ButtonFunction;
using firmware::link::check_param;
using firmware::link::find_param;
using firmware::link::Param;
using firmware::link::param_info;
using firmware::link::param_table;
using firmware::link::ParamStore;

std::filesystem::path params_temp_dir(const char* name) {
  const auto d = std::filesystem::temp_directory_path() / ("rovctl_params_" + std::string(name));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}
std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Params, EveryDefaultPassesItsOwnCheckAndEveryNameFitsAParamId) {
  char why[64];
  for (const auto& i : param_table()) {
    const std::size_t n = std::strlen(i.name.data());
    EXPECT_GE(n, 1u);
    EXPECT_LE(n, 16u) << i.name.data();
    for (std::size_t c = 0; c < n; ++c)
      EXPECT_TRUE(std::isupper(static_cast<unsigned char>(i.name[c])) ||
                  std::isdigit(static_cast<unsigned char>(i.name[c])) || i.name[c] == '_')
          << i.name.data();
    EXPECT_TRUE(check_param(static_cast<Param>(&i - param_table().data()), i.def, why, sizeof why))
        << i.name.data() << ": " << why;
    EXPECT_LE(i.min, i.max) << i.name.data();
  }
  EXPECT_EQ(param_table().size(), 77u);
}

TEST(Params, NamesAndButtonDefaultsAreArduSubs) {
  EXPECT_STREQ(param_info(Param::kJsGainDefault).name.data(), "JS_GAIN_DEFAULT");
  EXPECT_STREQ(param_info(firmware::link::btn_function(15, true)).name.data(), "BTN15_SFUNCTION");
  EXPECT_STREQ(param_info(firmware::link::mot_direction(7)).name.data(), "MOT_8_DIRECTION");
  EXPECT_STREQ(param_info(firmware::link::servo_function(16)).name.data(), "SERVO16_FUNCTION");
  // ArduSub's default_js_buttons, less the functions rovctl does not perform (input hold, pan, trim).
  const int expected[16] = {0, 5, 7, 6, 4, 1, 3, 21, 0, 23, 22, 42, 43, 33, 32, 0};
  for (int b = 0; b < 16; ++b) {
    EXPECT_EQ(param_info(firmware::link::btn_function(b, false)).def, expected[b]) << b;
    EXPECT_EQ(param_info(firmware::link::btn_function(b, true)).def, 0) << b;
  }
}

TEST(Params, FindTakesExactNamesOfUpToSixteenCharacters) {
  Param p{};
  ASSERT_TRUE(find_param("JS_GAIN_MAX", 16, p));
  EXPECT_EQ(p, Param::kJsGainMax);
  // A 16-character param_id has no NUL on the wire.
  const char sixteen[16] = {'F', 'S', '_', 'P', 'I', 'L', 'O', 'T', '_', 'T', 'I', 'M', 'E', 'O', 'U', 'T'};
  ASSERT_TRUE(find_param(sixteen, 16, p));
  EXPECT_EQ(p, Param::kFsPilotTimeout);
  EXPECT_FALSE(find_param("JS_GAIN", 16, p));       // a prefix
  EXPECT_FALSE(find_param("JS_GAIN_MAXX", 16, p));  // longer
  EXPECT_FALSE(find_param("js_gain_max", 16, p));   // case
  EXPECT_FALSE(find_param("", 16, p));
  EXPECT_FALSE(find_param("FS_PILOT_TIMEOUTX", 17, p));  // 17 characters is no name
}

TEST(Params, ChecksRefuseNonFiniteOutOfRangeFractionalAndUnperformedValues) {
  char why[64];
  EXPECT_FALSE(check_param(Param::kJsGainMax, std::nanf(""), why, sizeof why));
  EXPECT_STREQ(why, "not a finite number");
  EXPECT_FALSE(check_param(Param::kJsGainMax, INFINITY, why, sizeof why));
  EXPECT_FALSE(check_param(Param::kJsGainMax, 5.0f, why, sizeof why));
  EXPECT_STREQ(why, "5: must be in [0.2, 1]");
  EXPECT_FALSE(check_param(Param::kJsGainSteps, 2.5f, why, sizeof why));
  EXPECT_STREQ(why, "2.5: must be a whole number");
  EXPECT_FALSE(check_param(firmware::link::btn_function(3, false), 51.0f, why, sizeof why));  // relay_1_on
  EXPECT_STREQ(why, "51: not a value rovctl performs");
  EXPECT_FALSE(check_param(firmware::link::mot_direction(0), 0.0f, why, sizeof why));
  EXPECT_TRUE(check_param(firmware::link::mot_direction(0), -1.0f, why, sizeof why));
  EXPECT_TRUE(check_param(firmware::link::servo_function(9), 181.0f, why, sizeof why));
  EXPECT_FALSE(check_param(firmware::link::servo_function(9), 33.0f, why, sizeof why));
}

TEST(Params, StructuralValuesAreRefusedWhileArmedLiveOnesAreNot) {
  ParamStore s;
  char why[64];
  const uint32_t g0 = s.generation();
  EXPECT_TRUE(s.set(Param::kJsGainDefault, 0.8f, /*armed=*/true, why, sizeof why));
  EXPECT_FLOAT_EQ(s.get(Param::kJsGainDefault), 0.8f);
  EXPECT_GT(s.generation(), g0);
  EXPECT_FALSE(s.set(firmware::link::mot_direction(2), -1.0f, /*armed=*/true, why, sizeof why));
  EXPECT_STREQ(why, "structural: disarm first");
  EXPECT_EQ(s.get_int(firmware::link::mot_direction(2)), 1);
  EXPECT_TRUE(s.set(firmware::link::mot_direction(2), 1.0f, /*armed=*/true, why, sizeof why));  // no change
  EXPECT_TRUE(s.set(firmware::link::mot_direction(2), -1.0f, /*armed=*/false, why, sizeof why));
  EXPECT_EQ(s.get_int(firmware::link::mot_direction(2)), -1);
  EXPECT_FALSE(s.set(Param::kFsGcsTimeout, -1.0f, false, why, sizeof why));
  EXPECT_FLOAT_EQ(s.get(Param::kFsGcsTimeout), 3.0f);  // a refused value leaves the old one
}

TEST(ParamsFile, AMissingFileIsNothingChangedAndSavingWritesOnlyTheDifferences) {
  const auto d = params_temp_dir("save");
  const auto f = d / "params.parm";
  ParamStore s;
  s.set_base(Param::kFsGcsTimeout, 1.5f);  // the configuration's value
  EXPECT_EQ(firmware::config::load_params_file(f.string(), s), 0);
  char why[64];
  ASSERT_TRUE(s.set(Param::kJsGainMin, 0.3f, false, why, sizeof why));
  ASSERT_TRUE(s.set(firmware::link::btn_function(0, false), 32.0f, false, why, sizeof why));
  ASSERT_TRUE(s.set(Param::kFsGcsTimeout, 1.5f, false, why, sizeof why));  // the base: not written
  std::string err;
  ASSERT_TRUE(firmware::config::save_params_file(f.string(), s, err)) << err;
  const std::string text = read(f);
  EXPECT_NE(text.find("\nJS_GAIN_MIN 0.300000012\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nBTN0_FUNCTION 32\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("FS_GCS_TIMEOUT"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(d / "params.parm.tmp"));
  // Read back into a fresh store: the same values, exactly (%.9g round-trips a float).
  ParamStore r;
  EXPECT_EQ(firmware::config::load_params_file(f.string(), r), 2);
  EXPECT_EQ(r.get(Param::kJsGainMin), 0.3f);
  EXPECT_EQ(r.get_int(firmware::link::btn_function(0, false)), 32);
  // A folder that does not exist: false with the path.
  EXPECT_FALSE(firmware::config::save_params_file((d / "no" / "params.parm").string(), s, err));
  EXPECT_NE(err.find("no/params.parm.tmp"), std::string::npos) << err;
}

TEST(ParamsFile, EveryBadLineIsAnErrorNamingFileLineNameAndValue) {
  const auto d = params_temp_dir("bad");
  const auto f = d / "p.parm";
  const std::string file = f.string();
  const std::pair<const char*, std::string> cases[] = {
      {"JS_GAIN_MAX 0.9\nNOT_A_PARAM 1\n", file + ":2: NOT_A_PARAM = 1: unknown parameter"},
      {"JS_GAIN_MAX abc\n", file + ":1: JS_GAIN_MAX = abc: not a number"},
      {"JS_GAIN_MAX 1e99\n", file + ":1: JS_GAIN_MAX = 1e99: beyond a float's range"},
      {"JS_GAIN_MAX 7\n", file + ":1: JS_GAIN_MAX = 7: 7: must be in [0.2, 1]"},
      {"JS_GAIN_MAX nan\n", file + ":1: JS_GAIN_MAX = nan: not a finite number"},
      {"BTN2_FUNCTION 51\n", file + ":1: BTN2_FUNCTION = 51: 51: not a value rovctl performs"},
      {"# c\n\nJS_GAIN_MAX 0.9\nJS_GAIN_MAX 0.8\n", file + ":4: JS_GAIN_MAX = 0.8: given twice"},
      {"JS_GAIN_MAX\n", file + ":1: 'JS_GAIN_MAX': expected NAME VALUE"},
      {"JS_GAIN_MAX 0.9 0.8\n", file + ":1: 'JS_GAIN_MAX 0.9 0.8': expected NAME VALUE"},
  };
  for (const auto& [text, message] : cases) {
    write(f, text);
    ParamStore s;
    try {
      (void)firmware::config::load_params_file(file, s);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const firmware::config::ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
  // A folder is no parameters file (read_input_file refuses it without waiting on it).
  ParamStore s;
  EXPECT_THROW((void)firmware::config::load_params_file(d.string(), s), firmware::config::ConfigError);
}

TEST(ParamsBinding, TheRestartParametersStandForTheConfigurationAndGoBackIntoIt) {
  firmware::VehicleSetup setup;
  setup.vehicle.thrusters[4].reversed = true;
  setup.loop.failsafe.link_timeout_s = 1.25;
  setup.loop.failsafe.leak = firmware::FailsafeAction::kHold;
  setup.loop.envelope.max_depth_m = 60.0;
  ParamStore s;
  firmware::params_from_setup(setup, s);
  EXPECT_EQ(s.get_int(firmware::link::mot_direction(4)), -1);
  EXPECT_EQ(s.get_int(firmware::link::mot_direction(3)), 1);
  EXPECT_FLOAT_EQ(s.get(Param::kFsGcsTimeout), 1.25f);
  EXPECT_EQ(s.get_int(Param::kFsLeakAct), 1);
  EXPECT_FLOAT_EQ(s.get(Param::kEnvDepthMax), 60.0f);
  EXPECT_FLOAT_EQ(s.base(Param::kEnvDepthMax), 60.0f);
  char why[64];
  ASSERT_TRUE(s.set(firmware::link::mot_direction(0), -1.0f, false, why, sizeof why));
  ASSERT_TRUE(s.set(firmware::link::mot_direction(4), 1.0f, false, why, sizeof why));
  ASSERT_TRUE(s.set(Param::kFsLeakAct, 3.0f, false, why, sizeof why));
  ASSERT_TRUE(s.set(Param::kFsGcsTimeout, 4.0f, false, why, sizeof why));
  firmware::apply_params(s, setup);
  EXPECT_TRUE(setup.vehicle.thrusters[0].reversed);
  EXPECT_FALSE(setup.vehicle.thrusters[4].reversed);
  EXPECT_EQ(setup.loop.failsafe.leak, firmware::FailsafeAction::kDisarm);
  EXPECT_DOUBLE_EQ(setup.loop.failsafe.link_timeout_s, 4.0);
  EXPECT_DOUBLE_EQ(setup.loop.envelope.max_depth_m, 60.0);
}

}  // namespace
