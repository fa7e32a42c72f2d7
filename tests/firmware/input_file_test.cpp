// Input files (firmware/configio/toml_doc.hpp read_input_file): regular files only, a size cap, and messages
// that name the path and cut what they echo. A FIFO or /dev/zero must be refused at once, not read forever.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "firmware/configio/scenario_config.hpp"
#include "firmware/configio/vehicle_config.hpp"

namespace firmware::config {
namespace {

namespace fs = std::filesystem;

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("rov_input_file_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(InputFile, ADirectoryIsRefusedAsADirectory) {
  const fs::path d = temp_dir();
  const std::string msg = refusal([&] { (void)load_vehicle(d.string()); });
  EXPECT_NE(msg.find(d.string() + ": is a directory"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("mass_kg"), std::string::npos) << "blames the file, not a key: " << msg;
}

TEST(InputFile, AFifoIsRefusedWithoutWaitingForAWriter) {
  const fs::path f = temp_dir() / "vehicle.fifo";
  fs::remove(f);
  ASSERT_EQ(::mkfifo(f.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = refusal([&] { (void)load_scenario(f.string()); });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(msg.find("is a FIFO"), std::string::npos) << msg;
  EXPECT_LT(s, 1.0);
  fs::remove(f);
}

TEST(InputFile, ACharacterDeviceIsRefused) {
  const std::string msg = refusal([&] { (void)load_vehicle("/dev/zero"); });
  EXPECT_NE(msg.find("/dev/zero: is a character device"), std::string::npos) << msg;
}

TEST(InputFile, AFileOverTheCapIsRefusedWithItsSize) {
  const fs::path f = temp_dir() / "big.toml";
  {
    std::ofstream o(f);
    o << "# " << std::string(kMaxConfigBytes, 'x') << "\n";
  }
  const std::string msg = refusal([&] { (void)load_vehicle(f.string()); });
  EXPECT_NE(msg.find("is " + std::to_string(kMaxConfigBytes + 3) + " bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at most " + std::to_string(kMaxConfigBytes)), std::string::npos) << msg;
  fs::remove(f);
}

TEST(InputFile, AMissingFileNamesThePathAndTheReason) {
  const std::string msg = refusal([&] { (void)load_vehicle("/nonexistent/vehicle.toml"); });
  EXPECT_NE(msg.find("/nonexistent/vehicle.toml: cannot open file (No such file or directory)"),
            std::string::npos)
      << msg;
}

TEST(InputFile, ARegularFileIsReadWhole) {
  const fs::path f = temp_dir() / "small.txt";
  std::ofstream(f) << "abc\n";
  EXPECT_EQ(read_input_file(f.string(), 4), "abc\n");
  EXPECT_NE(refusal([&] { (void)read_input_file(f.string(), 3); }).find("is 4 bytes"), std::string::npos);
  fs::remove(f);
}

TEST(InputFile, ALongUnknownKeyIsCutInTheMessage) {
  const std::string key(100000, 'k');
  const std::string msg =
      refusal([&] { (void)parse_vehicle(TomlDoc::parse("[vehicle]\n" + key + " = 1\n", "v.toml")); });
  ASSERT_NE(msg, "");
  EXPECT_LT(msg.size(), 1000u) << msg.size();
  EXPECT_NE(msg.find("v.toml: vehicle.kkk"), std::string::npos) << msg.substr(0, 200);
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg.substr(0, 200);
}

}  // namespace
}  // namespace firmware::config
