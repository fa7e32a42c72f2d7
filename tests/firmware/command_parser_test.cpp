// Strict parsing of topside command datagrams: every accept and reject case, reason counting, and robustness
// against random and mutated bytes.
#include "firmware/link/command_parser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

namespace {

using firmware::link::Command;
using firmware::link::CommandParser;
using firmware::link::CommandType;
using firmware::FlightMode;
using firmware::link::RejectReason;

struct Reject {
  const char* datagram;
  RejectReason reason;
  const char* field;
};

TEST(CommandParser, AcceptsEachTypeWithAndWithoutSeq) {
  CommandParser p;
  Command c;
  ASSERT_TRUE(p.parse(R"({"type":"heartbeat"})", c).ok());
  EXPECT_EQ(c.type, CommandType::kHeartbeat);
  EXPECT_FALSE(c.has_seq);
  ASSERT_TRUE(p.parse("{\"type\":\"arm\",\"seq\":7}\n", c).ok());
  EXPECT_EQ(c.type, CommandType::kArm);
  EXPECT_TRUE(c.has_seq);
  EXPECT_EQ(c.seq, 7);
  ASSERT_TRUE(p.parse(" { \"seq\" : 9007199254740993 , \"type\" : \"disarm\" } \r\n", c).ok());
  EXPECT_EQ(c.type, CommandType::kDisarm);
  EXPECT_EQ(c.seq, 9007199254740993LL);
  ASSERT_TRUE(p.parse(R"({"type":"mode","mode":"surface"})", c).ok());
  EXPECT_EQ(c.type, CommandType::kMode);
  EXPECT_EQ(c.mode, FlightMode::kSurface);
  ASSERT_TRUE(p.parse(R"({"type":"mode","mode":"guided"})", c).ok());
  EXPECT_EQ(c.mode, FlightMode::kGuided);
  ASSERT_TRUE(p.parse(R"({"type":"mode","mode":"auto"})", c).ok());
  EXPECT_EQ(c.mode, FlightMode::kAuto);
  EXPECT_EQ(p.accepted(), 6u);
  // Every name of the flight-mode table parses to its mode (one table: firmware/loop/flight_mode.hpp).
  for (const firmware::FlightModeInfo& i : firmware::kFlightModes) {
    const std::string d = std::string(R"({"type":"mode","mode":")") + i.name + "\"}";
    ASSERT_TRUE(p.parse(d, c).ok()) << d;
    EXPECT_EQ(c.mode, i.mode) << d;
  }
  // Names outside the table are bad values.
  for (const char* d : {R"({"type":"mode","mode":"hold"})", R"({"type":"mode","mode":"scenario"})"}) {
    const auto r = p.parse(d, c);
    EXPECT_EQ(r.reason, RejectReason::kBadValue) << d;
  }
  EXPECT_EQ(p.rejected_total(), 2u);
}

TEST(CommandParser, SetpointValuesAndOptionalNu) {
  CommandParser p;
  Command c;
  ASSERT_TRUE(p.parse(R"({"type":"setpoint","eta_d":[1,-2.5,3e1,0.1,-0.2E-1,3.14159]})", c).ok());
  EXPECT_EQ(c.type, CommandType::kSetpoint);
  EXPECT_FALSE(c.has_nu_d);
  const double eta[6] = {1, -2.5, 30, 0.1, -0.02, 3.14159};
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(c.eta_d[i], eta[i]) << i;
  for (double v : c.nu_d) EXPECT_EQ(v, 0.0);
  ASSERT_TRUE(
      p.parse(R"({"nu_d":[0.5,0,0,0,0,-0.1],"eta_d":[0,0,2,0,0,0],"type":"setpoint","seq":3})", c).ok());
  EXPECT_TRUE(c.has_nu_d);
  EXPECT_DOUBLE_EQ(c.nu_d[0], 0.5);
  EXPECT_DOUBLE_EQ(c.nu_d[5], -0.1);
  EXPECT_DOUBLE_EQ(c.eta_d[2], 2.0);
  // Underflow is a finite zero, not an error.
  ASSERT_TRUE(p.parse(R"({"type":"setpoint","eta_d":[1e-999,0,0,0,0,0]})", c).ok());
  EXPECT_EQ(c.eta_d[0], 0.0);
  // Escapes in strings decode before matching.
  ASSERT_TRUE(p.parse(R"({"type":"\u0061rm"})", c).ok());
  EXPECT_EQ(c.type, CommandType::kArm);
}

TEST(CommandParser, RejectsEachCaseWithReasonAndFieldAndCountsIt) {
  const std::string big = "{\"type\":\"heartbeat\"}" + std::string(1100, ' ');
  const Reject cases[] = {
      {"", RejectReason::kSyntax, ""},
      {"   \n", RejectReason::kSyntax, ""},
      {"hello", RejectReason::kSyntax, ""},
      {R"({"type":"arm")", RejectReason::kSyntax, "type"},
      {R"({"type":"arm",})", RejectReason::kSyntax, ""},
      {R"({"type" "arm"})", RejectReason::kSyntax, ""},
      {"{\"type\":\"ar\x01m\"}", RejectReason::kSyntax, "type"},
      {R"({"type":"a\qrm"})", RejectReason::kSyntax, "type"},
      {R"({"type":"setpoint","eta_d":[1,2,3,4,5,01]})", RejectReason::kSyntax, "eta_d"},  // leading zero
      {R"({"type":"setpoint","eta_d":[1,2,3,4,5,1.]})", RejectReason::kSyntax, "eta_d"},
      {R"({"type":"setpoint","eta_d":[1,2,3,4,5,-]})", RejectReason::kSyntax, "eta_d"},
      {R"({"type":"setpoint","eta_d":[1,2,3,4,5,6,]})", RejectReason::kSyntax, "eta_d"},
      {R"({"type":"setpoint","eta_d":[1,2,3,4,5 6]})", RejectReason::kSyntax, "eta_d"},
      {R"(["type","arm"])", RejectReason::kNotObject, ""},
      {"42", RejectReason::kNotObject, ""},
      {"null", RejectReason::kNotObject, ""},
      {R"("arm")", RejectReason::kNotObject, ""},
      {R"({"type":"arm"}x)", RejectReason::kTrailingGarbage, ""},
      {"{\"type\":\"arm\"}\n{\"type\":\"disarm\"}\n", RejectReason::kTrailingGarbage, ""},
      {R"({"type":{"t":"arm"}})", RejectReason::kNesting, "type"},
      {R"({"type":["arm"]})", RejectReason::kNesting, "type"},
      {R"({"type":"setpoint","eta_d":[[1],2,3,4,5,6]})", RejectReason::kNesting, "eta_d"},
      {R"({"type":"setpoint","eta_d":[{},2,3,4,5,6]})", RejectReason::kNesting, "eta_d"},
      {R"({"type":"setpoint","eta_d":{"x":1}})", RejectReason::kNesting, "eta_d"},
      {R"({"type":"arm","seq":[1]})", RejectReason::kNesting, "seq"},
      {R"({"type":"arm","type":"disarm"})", RejectReason::kDuplicateKey, "type"},
      {R"({"type":"arm","seq":1,"seq":2})", RejectReason::kDuplicateKey, "seq"},
      {R"({"type":"launch"})", RejectReason::kUnknownType, "type"},
      {R"({"type":"ARM"})", RejectReason::kUnknownType, "type"},
      {R"({"type":"heartbeat_but_much_longer_than_thirty_two_bytes"})", RejectReason::kUnknownType, "type"},
      {R"({"type":"arm","force":true})", RejectReason::kUnknownField, "force"},
      {R"({"type":"heartbeat","eta_d":[0,0,0,0,0,0]})", RejectReason::kUnknownField, "eta_d"},
      {R"({"type":"arm","nu_d":[0,0,0,0,0,0]})", RejectReason::kUnknownField, "nu_d"},
      {R"({"type":"setpoint","mode":"hold","eta_d":[0,0,0,0,0,0]})", RejectReason::kUnknownField, "mode"},
      {R"({})", RejectReason::kMissingField, "type"},
      {R"({"seq":1})", RejectReason::kMissingField, "type"},
      {R"({"type":"setpoint"})", RejectReason::kMissingField, "eta_d"},
      {R"({"type":"setpoint","nu_d":[0,0,0,0,0,0]})", RejectReason::kMissingField, "eta_d"},
      {R"({"type":"mode"})", RejectReason::kMissingField, "mode"},
      {R"({"type":1})", RejectReason::kWrongType, "type"},
      {R"({"type":true})", RejectReason::kWrongType, "type"},
      {R"({"type":"mode","mode":2})", RejectReason::kWrongType, "mode"},
      {R"({"type":"arm","seq":"1"})", RejectReason::kWrongType, "seq"},
      {R"({"type":"arm","seq":1.5})", RejectReason::kWrongType, "seq"},
      {R"({"type":"arm","seq":1e3})", RejectReason::kWrongType, "seq"},
      {R"({"type":"setpoint","eta_d":5})", RejectReason::kWrongType, "eta_d"},
      {R"({"type":"setpoint","eta_d":"0,0,0,0,0,0"})", RejectReason::kWrongType, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,"0",0,0,0]})", RejectReason::kWrongType, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,null,0,0,0]})", RejectReason::kWrongType, "eta_d"},
      {R"({"type":"setpoint","eta_d":[]})", RejectReason::kWrongLength, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,0,0,0]})", RejectReason::kWrongLength, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,0,0,0,0,0]})", RejectReason::kWrongLength, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,0,0,0,0],"nu_d":[1,2]})", RejectReason::kWrongLength, "nu_d"},
      {R"({"type":"setpoint","eta_d":[NaN,0,0,0,0,0]})", RejectReason::kNonFinite, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,Infinity,0,0,0,0]})", RejectReason::kNonFinite, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,-Infinity,0,0,0]})", RejectReason::kNonFinite, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,0,1e999,0,0]})", RejectReason::kNonFinite, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,0,0,-1.8e308,0]})", RejectReason::kNonFinite, "eta_d"},
      {R"({"type":"setpoint","eta_d":[0,0,0,0,0,0],"nu_d":[0,0,0,0,0,inf]})", RejectReason::kNonFinite,
       "nu_d"},
      {R"({"type":"arm","seq":NaN})", RejectReason::kNonFinite, "seq"},
      {R"({"type":"mode","mode":"dive"})", RejectReason::kBadValue, "mode"},
      {R"({"type":"arm","seq":-1})", RejectReason::kBadValue, "seq"},
      {R"({"type":"arm","seq":99999999999999999999})", RejectReason::kBadValue, "seq"},
  };
  CommandParser p;
  std::array<uint64_t, static_cast<std::size_t>(RejectReason::kCount)> expected{};
  for (const auto& k : cases) {
    Command c;
    c.seq = -42;
    const auto r = p.parse(k.datagram, c);
    EXPECT_EQ(r.reason, k.reason) << k.datagram << " -> " << firmware::link::reason_name(r.reason);
    EXPECT_STREQ(r.field, k.field) << k.datagram;
    EXPECT_EQ(c.seq, -42) << "out written on reject: " << k.datagram;
    ++expected[static_cast<std::size_t>(k.reason)];
  }
  {
    Command c;
    const auto r = p.parse(big, c);
    EXPECT_EQ(r.reason, RejectReason::kOversized);
    ++expected[static_cast<std::size_t>(RejectReason::kOversized)];
  }
  // Every reason of the parser is exercised at least once and counted exactly (envelope is the channel's:
  // Envelope.TheCommandChannelRefusesASetpointOutsideWithTheReason).
  for (std::size_t i = 1; i < expected.size(); ++i) {
    if (static_cast<RejectReason>(i) == RejectReason::kEnvelope) continue;
    EXPECT_GT(expected[i], 0u) << "no case for " << firmware::link::reason_name(static_cast<RejectReason>(i));
    EXPECT_EQ(p.rejected(static_cast<RejectReason>(i)), expected[i])
        << firmware::link::reason_name(static_cast<RejectReason>(i));
  }
  EXPECT_EQ(p.accepted(), 0u);
}

TEST(CommandParser, SizeLimitIsExactly1024Bytes) {
  CommandParser p;
  Command c;
  std::string d = R"({"type":"heartbeat"})";
  d += std::string(firmware::link::kMaxDatagramBytes - d.size() - 1, ' ') + "\n";
  ASSERT_EQ(d.size(), firmware::link::kMaxDatagramBytes);
  EXPECT_TRUE(p.parse(d, c).ok());
  d.insert(d.begin(), ' ');
  EXPECT_EQ(p.parse(d, c).reason, RejectReason::kOversized);
}

TEST(CommandParser, UnknownKeyIsEchoedTruncated) {
  CommandParser p;
  Command c;
  const std::string key(100, 'k');
  const auto r = p.parse("{\"" + key + "\":1,\"type\":\"arm\"}", c);
  EXPECT_EQ(r.reason, RejectReason::kUnknownField);
  EXPECT_EQ(std::string(r.field), key.substr(0, 32));
}

// Random bytes and mutations of valid messages: the parser never crashes (run under ASan/UBSan in CI), and no
// accepted set-point ever carries a non-finite value.
TEST(CommandParser, RandomAndMutatedDatagramsAreSafe) {
  const char* seeds[] = {
      R"({"type":"setpoint","eta_d":[1,-2.5,3e1,0.1,-0.2E-1,3.14159],"nu_d":[0.5,0,0,0,0,-0.1],"seq":12})",
      R"({"type":"heartbeat","seq":1})",
      R"({"type":"mode","mode":"surface"})",
      R"({"type":"arm"})",
      R"({"type":"setpoint","eta_d":[1e308,1e-308,-0,0.0,9e307,-9e307]})",
  };
  const char alphabet[] = "{}[]\":,.-+eE0123456789 \n\\uNaIfityp";
  std::mt19937_64 rng(20261213);
  CommandParser p;
  uint64_t accepted = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    std::string d;
    if (i % 4 == 0) {
      d.resize(rng() % 1100);
      for (auto& ch : d) ch = static_cast<char>(rng() & 0xff);
    } else {
      d = seeds[rng() % std::size(seeds)];
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !d.empty(); ++e) {
        const std::size_t at = rng() % d.size();
        switch (rng() % 4) {
          case 0:
            d[at] = alphabet[rng() % (sizeof alphabet - 1)];
            break;
          case 1:
            d.erase(at, 1 + rng() % 3);
            break;
          case 2:
            d.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]);
            break;
          default:
            d.insert(at, d.substr(at, rng() % 8));
            break;
        }
      }
    }
    Command c;
    const auto r = p.parse(d, c);
    ASSERT_NE(r.field, nullptr);
    if (r.ok()) {
      ++accepted;
      for (double v : c.eta_d) ASSERT_TRUE(std::isfinite(v)) << d;
      for (double v : c.nu_d) ASSERT_TRUE(std::isfinite(v)) << d;
    } else {
      ASSERT_GT(r.reason, RejectReason::kNone);
      ASSERT_LT(r.reason, RejectReason::kCount);
    }
  }
  EXPECT_EQ(p.accepted() + p.rejected_total(), static_cast<uint64_t>(kN));
  EXPECT_EQ(p.accepted(), accepted);
  // The mutations must leave some messages valid, or the test checks nothing about accepted values.
  EXPECT_GT(accepted, 1000u);
}

}  // namespace
