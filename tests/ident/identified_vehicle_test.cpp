// Issue 22's closed loop on the scoreboard (docs/scoreboard.md, "identified vehicle"): on identification's
// plant A (host_sim/scenarios/scoreboard/step_identified.toml), the tuned LQI designed on the vehicle file
// identified from one sensors-mode identification flight settles the step sooner and holds it closer than the
// tuned LQI of the shipped file, with raw steps and with trajectories.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>

#include "firmware/app/scoreboard_identified.hpp"
#include "firmware/configio/lqr_config.hpp"
#include "firmware/configio/vehicle_config.hpp"
#include "tests/support/source_tree.hpp"

namespace firmware::scoreboard {
namespace {

using rov_test::kRoot;
namespace fs = std::filesystem;

struct Board {
  std::string dir;
  IdentifiedBoard b;
  Board()
      : dir((fs::temp_directory_path() / ("rov_identified_board_" + std::to_string(::getpid()))).string()),
        b(identified_board(kRoot, dir)) {}
  ~Board() { fs::remove_all(dir); }
};

const IdentifiedBoard& board() {
  static const Board b;
  return b.b;
}

const IdentifiedRow& row(bool identified, bool trajectory) {
  for (const auto& r : board().rows)
    if (r.identified == identified && r.trajectory == trajectory) return r;
  ADD_FAILURE() << "no row identified=" << identified << " trajectory=" << trajectory;
  static const IdentifiedRow none;
  return none;
}

TEST(IdentifiedVehicleSim, IdentifiedLqiSettlesSoonerAndHoldsCloserThanShippedLqiOnTheMismatchedPlant) {
  for (const bool trajectory : {false, true}) {
    const IdentifiedRow& shipped = row(false, trajectory);
    const IdentifiedRow& identified = row(true, trajectory);
    std::printf("%s: settle %.2f s, hold max %.4f m; %s: settle %.2f s, hold max %.4f m (bound %.3f s)\n",
                shipped.label.c_str(), shipped.score.settling_s.value_or(-1), shipped.score.hold_max_err_m,
                identified.label.c_str(), identified.score.settling_s.value_or(-1),
                identified.score.hold_max_err_m, board().bound_s);
    ASSERT_TRUE(shipped.score.settling_s.has_value()) << shipped.label;
    ASSERT_TRUE(identified.score.settling_s.has_value()) << identified.label;
    EXPECT_LT(*identified.score.settling_s, *shipped.score.settling_s) << identified.label;
    EXPECT_LT(identified.score.hold_max_err_m, shipped.score.hold_max_err_m) << identified.label;
    EXPECT_TRUE(identified.score.armed_to_end);
    EXPECT_EQ(identified.score.heap_allocations_after_start, 0u);
  }
}

TEST(IdentifiedVehicleSim, FliesGainsDesignedOnTheIdentifiedFileOnThePlantOfTheShippedFile) {
  const IdentifiedBoard& b = board();
  // The scenario's [truth] is identification's plant A on the shipped file (docs/identification.md).
  const control::Vec6 alt = (control::Vec6() << 0.3, -0.3, 0.3, -0.3, 0.3, -0.3).finished();
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(b.plant.added_mass(j), b.shipped.added_mass(j) * (1 + alt(j)), 1e-9) << j;
    EXPECT_NEAR(b.plant.linear_damping(j), b.shipped.linear_damping(j) * (1 - alt(j)), 1e-9) << j;
    EXPECT_NEAR(b.plant.quadratic_damping(j), b.shipped.quadratic_damping(j) * (1 + alt(j)), 1e-9) << j;
  }
  EXPECT_NEAR(b.plant.buoyancy_n, b.shipped.buoyancy_n + 5.0, 1e-9);
  // The identified file is what the fit found (written to 6 significant digits, as rov-design identify writes
  // it), and its gains load as the firmware loads them.
  const control::VehicleParams v = config::load_vehicle(b.vehicle_file);
  EXPECT_NEAR(v.added_mass(0), b.fit.vehicle.added_mass(0), 1e-5 * b.fit.vehicle.added_mass(0));
  EXPECT_NEAR(v.buoyancy_n, b.fit.vehicle.buoyancy_n, 1e-5 * b.fit.vehicle.buoyancy_n);
  EXPECT_NEAR(v.added_mass(0), b.plant.added_mass(0), 0.05 * b.plant.added_mass(0));
  EXPECT_NE(v.added_mass(0), b.shipped.added_mass(0));
  const config::LqrGainsFile g =
      config::load_flight_gains(b.gains_file, b.controller_file, b.vehicle_file, v, 100.0);
  const config::LqrGainsFile shipped =
      config::load_flight_gains(kRoot + "/firmware/config/lqi_tuned_gains.toml", b.shipped_controller_file,
                                b.shipped_vehicle_file, b.shipped, 100.0);
  EXPECT_GT((g.gains.points[0].k_lqi - shipped.gains.points[0].k_lqi).norm(),
            1e-3 * shipped.gains.points[0].k_lqi.norm());
}

TEST(IdentifiedVehicleSim, TheCommandLineToolsMakeTheSameVehicleFileAndGainsFromTheSameLog) {
  // rov-design identify on the board's identification log, then rov-design lqr on its output:
  // the values and gains the board flew.
#ifdef ROV_UNDER_EMULATION
  GTEST_SKIP() << "under emulation: std::system cannot start the target's rov-design (no binfmt for qemu)";
#endif
  const IdentifiedBoard& b = board();
  const std::string dir = fs::path(b.vehicle_file).parent_path().string();
  const std::string bin = std::string(ROV_BINARY_DIR) + "/bin/rov-design";
  const std::string vehicle = dir + "/cli_identified.toml", gains = dir + "/cli_gains.toml";
  const std::string identify = bin + " identify --log " + dir + "/identification_log --vehicle " +
                               b.shipped_vehicle_file + " --write " + vehicle + " > " + dir +
                               "/cli_identify.txt 2>&1";
  ASSERT_EQ(std::system(identify.c_str()), 0) << identify;
  const control::VehicleParams cli = config::load_vehicle(vehicle),
                               board_v = config::load_vehicle(b.vehicle_file);
  EXPECT_EQ(cli.added_mass, board_v.added_mass);
  EXPECT_EQ(cli.linear_damping, board_v.linear_damping);
  EXPECT_EQ(cli.quadratic_damping, board_v.quadratic_damping);
  EXPECT_EQ(cli.buoyancy_n, board_v.buoyancy_n);
  EXPECT_EQ(cli.cg_m, board_v.cg_m);
  const std::string lqr = bin + " lqr --vehicle " + b.vehicle_file + " --controller " + b.controller_file +
                          " --write " + gains + " > " + dir + "/cli_lqr.txt 2>&1";
  ASSERT_EQ(std::system(lqr.c_str()), 0) << lqr;
  const config::LqrGainsFile g = config::load_lqr_gains(gains, b.vehicle_file, b.controller_file);
  const config::LqrGainsFile flown = config::load_lqr_gains(b.gains_file, b.vehicle_file, b.controller_file);
  ASSERT_EQ(g.gains.count, flown.gains.count);
  for (int i = 0; i < g.gains.count; ++i)
    EXPECT_EQ(g.gains.points[i].k_lqi, flown.gains.points[i].k_lqi) << i;
}

}  // namespace
}  // namespace firmware::scoreboard
