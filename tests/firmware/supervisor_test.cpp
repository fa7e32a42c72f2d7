// The supervisor's transition table, row by row against the rules it implements (written here independently
// of the table): the pilot's arm starts flying from disarmed only; the pilot's disarm ends everything (and
// clears an active failsafe); a cause's action applies when armed, escalates by severity (disarm > surface >
// hold > warn) and never de-escalates; a cause while disarmed is only logged. docs/failsafes.md shows the
// same table (checked below).
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/loop/supervisor.hpp"

namespace firmware {
namespace {

using S = SupervisorState;
using E = SupervisorEvent;

int severity(FailsafeAction a) {
  return static_cast<int>(a);
}  // warn < hold < surface < disarm

S state_for(FailsafeAction a) {
  return a == FailsafeAction::kHold      ? S::kHold
         : a == FailsafeAction::kSurface ? S::kSurface
                                         : S::kFailsafeDisarmed;
}

/// The rule's answer for (from, event).
SupervisorTransition expected(S from, E e) {
  SupervisorTransition t{from, e, from, {}};
  const bool failing = from == S::kHold || from == S::kSurface || from == S::kFailsafeDisarmed;
  if (e == E::kArm) {
    if (from == S::kDisarmed) {
      t.to = S::kArmed;
      t.effects.armed_event = true;
      t.effects.rearm_detectors = true;
    }
    return t;
  }
  if (e == E::kDisarm) {
    if (from != S::kDisarmed) {
      t.to = S::kDisarmed;
      t.effects.disarmed_event = true;
      t.effects.disarm_outputs = true;
      t.effects.cleared_event = failing;
    }
    return t;
  }
  const FailsafeAction a = e == E::kHold      ? FailsafeAction::kHold
                           : e == E::kSurface ? FailsafeAction::kSurface
                           : e == E::kWarn    ? FailsafeAction::kWarn
                                              : FailsafeAction::kDisarm;
  if (from == S::kDisarmed || a == FailsafeAction::kWarn) return t;  // logged only
  if (from == S::kArmed || severity(a) > severity(action_of(from))) {
    t.to = state_for(a);
    t.effects.failsafe_event = true;
    t.effects.latch_pose = from == S::kArmed;  // the pose of the moment the failsafe began
    t.effects.disarm_outputs = a == FailsafeAction::kDisarm;
  }
  return t;
}

bool same(const SupervisorEffects& a, const SupervisorEffects& b) {
  return a.armed_event == b.armed_event && a.disarmed_event == b.disarmed_event &&
         a.failsafe_event == b.failsafe_event && a.cleared_event == b.cleared_event &&
         a.latch_pose == b.latch_pose && a.disarm_outputs == b.disarm_outputs &&
         a.rearm_detectors == b.rearm_detectors;
}

class SupervisorRow : public ::testing::TestWithParam<std::size_t> {};

TEST_P(SupervisorRow, FollowsTheRule) {
  const SupervisorTransition& row = kSupervisorTable[GetParam()];
  const auto n_events = static_cast<std::size_t>(E::kCount);
  EXPECT_EQ(static_cast<std::size_t>(row.from), GetParam() / n_events) << "rows are state-major";
  EXPECT_EQ(static_cast<std::size_t>(row.event), GetParam() % n_events);
  EXPECT_EQ(&transition(row.from, row.event), &row);
  const SupervisorTransition want = expected(row.from, row.event);
  EXPECT_EQ(row.to, want.to) << to_string(row.from) << " + " << to_string(row.event) << " → "
                             << to_string(row.to) << ", the rule says " << to_string(want.to);
  EXPECT_TRUE(same(row.effects, want.effects)) << to_string(row.from) << " + " << to_string(row.event);
  // Consistency of the states themselves.
  EXPECT_EQ(mode_of(row.to) == Mode::kFailsafe, action_of(row.to) != FailsafeAction::kWarn);
}

INSTANTIATE_TEST_SUITE_P(EveryRow, SupervisorRow, ::testing::Range<std::size_t>(0, kSupervisorTable.size()),
                         [](const ::testing::TestParamInfo<std::size_t>& i) {
                           const SupervisorTransition& r = kSupervisorTable[i.param];
                           std::string n = std::string(to_string(r.from)) + "_" + to_string(r.event);
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(Supervisor, TheFailsafePageShowsTheTable) {
  std::ifstream in(std::string(ROV_SOURCE_DIR) + "/docs/failsafes.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string page = ss.str();
  for (const SupervisorTransition& r : kSupervisorTable) {
    if (r.from == r.to && !r.effects.failsafe_event)
      continue;  // the page lists the rows that change something
    const std::string line =
        std::string("| ") + to_string(r.from) + " | " + to_string(r.event) + " | " + to_string(r.to) + " |";
    EXPECT_NE(page.find(line), std::string::npos) << "docs/failsafes.md lacks the row: " << line;
  }
}

}  // namespace
}  // namespace firmware
