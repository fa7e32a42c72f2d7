// Regression tests for hostile-input findings in the drivers' parsers (tests/fuzz, docs/fuzzing.md).
#include <gtest/gtest.h>

#include "drivers/dvl_a50/a50_protocol.hpp"

namespace {

// A `status` beyond int32 was rejected, but only after static_cast<int32_t> of the out-of-range double
// (undefined behaviour, reported by UBSan under the fuzzer). In the asan preset's suite the old code halts here.
TEST(DriversHostileInput, A50StatusOutOfIntRangeIsRejectedWithoutConversion) {
  for (
      const char* line :
      {R"({"type":"position_local","ts":1,"x":0,"y":0,"z":0,"std":0,"roll":0,"pitch":0,"yaw":0,"status":5.2e25})",
       R"({"type":"velocity","vx":0,"vy":0,"vz":0,"velocity_valid":true,"status":-3e9})"}) {
    drivers::a50::Report r;
    r.velocity.status = 7;
    r.position.status = 7;
    EXPECT_EQ(drivers::a50::parse_line(line, r), hal::Status::kBadData) << line;
    EXPECT_EQ(r.velocity.status, 7) << line;
    EXPECT_EQ(r.position.status, 7) << line;
  }
}

}  // namespace
