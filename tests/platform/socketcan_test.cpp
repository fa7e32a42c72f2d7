// SocketCAN backend on the host. This machine's kernel has no CAN, so only the failure paths run here; the
// real socket path runs in the VM (tests/vm, ctest vm.socketcan).
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "platform/linux/socketcan.hpp"

using platform::linux_os::CanFilter;
using platform::linux_os::SocketCan;

TEST(SocketCan, BadInterfaceNameIsRejectedWithMessage) {
  SocketCan can;
  EXPECT_EQ(can.open(""), hal::Status::kInvalidArgument);
  EXPECT_EQ(can.open("a-name-much-longer-than-ifnamsiz"), hal::Status::kInvalidArgument);
  EXPECT_NE(std::string(can.error()).find("bad interface name"), std::string::npos);
  EXPECT_FALSE(can.is_open());
}

TEST(SocketCan, MissingInterfaceOrMissingCanFailsCleanly) {
  SocketCan can;
  const hal::Status s = can.open("rovnocan7");
  // Without CAN in the kernel: kNotSupported; with CAN but no such interface: kNoDevice. Never kOk.
  EXPECT_TRUE(s == hal::Status::kNotSupported || s == hal::Status::kNoDevice) << hal::to_string(s);
  EXPECT_NE(std::string(can.error()).find("rovnocan7"), std::string::npos) << can.error();
  hal::CanFrame f;
  EXPECT_EQ(can.send(f), hal::Status::kClosed);
  EXPECT_EQ(can.receive(f, 1'000'000), hal::Status::kClosed);
}

TEST(SocketCan, TooManyFiltersRejected) {
  SocketCan can;
  CanFilter filters[SocketCan::kMaxFilters + 1] = {};
  EXPECT_EQ(can.open("vcan0", filters), hal::Status::kInvalidArgument);
}
