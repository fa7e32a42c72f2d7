#include "firmware/link/topside.hpp"

#include <cstdio>

namespace firmware::link {

std::size_t TopsideStatus::format(char* buf, std::size_t cap) const noexcept {
  const auto m = static_cast<Mode>(loop_mode.load(std::memory_order_relaxed));
  const char* fs = m == Mode::kFailsafe
                       ? to_string(static_cast<FailsafeAction>(failsafe.load(std::memory_order_relaxed)))
                       : "none";
  double e[6];
  for (std::size_t i = 0; i < 6; ++i) e[i] = eta[i].load(std::memory_order_relaxed);
  char refused[96] = "";
  if (const char* why = mode_refusal.load(std::memory_order_acquire))
    std::snprintf(refused, sizeof refused, ",\"refused\":\"%s: %s\"",
                  flight_mode_name(static_cast<FlightMode>(refused_mode.load(std::memory_order_relaxed))),
                  why);
  const int n =
      std::snprintf(buf, cap,
                    "{\"state\":\"%s\",\"failsafe\":\"%s\",\"mode\":\"%s\",\"ready\":%s,\"t\":%.3f,"
                    "\"eta\":[%.4f,%.4f,%.4f,%.4f,%.4f,%.4f]%s}",
                    to_string(m), fs,
                    flight_mode_name(static_cast<FlightMode>(flight_mode.load(std::memory_order_relaxed))),
                    ready.load(std::memory_order_relaxed) ? "true" : "false",
                    t_s.load(std::memory_order_relaxed), e[0], e[1], e[2], e[3], e[4], e[5], refused);
  if (n <= 0) return 0;
  return static_cast<std::size_t>(n) < cap ? static_cast<std::size_t>(n) : 0;
}

Topside::Topside(const TopsideConfig& cfg, hal::Clock& clock, FlightModes& modes)
    : channel_(cfg.channel, clock, mailbox_), setpoints_(mailbox_), modes_(modes) {
  // A state line asked for before the loop's first step names the vehicle's mode, not FlightMode's first.
  status_.flight_mode.store(static_cast<uint8_t>(modes_.mode()), std::memory_order_relaxed);
  channel_.set_state_hook([this](char* buf, std::size_t cap) { return status_.format(buf, cap); });
  channel_.set_setpoint_check([this, env = cfg.envelope](const Command& c, char* why, std::size_t cap) {
    control::Setpoint sp;
    control::Vec6 eta;
    for (std::size_t i = 0; i < 6; ++i) {
      sp.eta_d(static_cast<int>(i)) = c.eta_d[i];
      sp.nu_d(static_cast<int>(i)) = c.nu_d[i];
      eta(static_cast<int>(i)) = status_.eta[i].load(std::memory_order_relaxed);
    }
    const EnvelopeCheck r = check_setpoint(sp, eta, env);
    if (!r.ok()) (void)describe(r, why, cap);
    return r.ok();
  });
}

void Topside::before_step(Loop& loop) noexcept {
  if (mailbox_.take_disarm()) loop.request_disarm();
  if (mailbox_.take_arm()) loop.request_arm();
  FlightMode m;
  if (mailbox_.take_mode(m)) {
    const char* why = modes_.request(m, loop.state().health.xy_valid);
    status_.refused_mode.store(static_cast<uint8_t>(m), std::memory_order_relaxed);
    status_.mode_refusal.store(why, std::memory_order_release);
  }
}

void Topside::after_step(const Loop& loop, double t_s) noexcept {
  status_.loop_mode.store(static_cast<uint8_t>(loop.mode()), std::memory_order_relaxed);
  status_.failsafe.store(static_cast<uint8_t>(loop.failsafe_action()), std::memory_order_relaxed);
  status_.flight_mode.store(static_cast<uint8_t>(modes_.mode()), std::memory_order_relaxed);
  status_.ready.store(loop.estimator_ready(), std::memory_order_relaxed);
  for (std::size_t i = 0; i < 6; ++i)
    status_.eta[i].store(loop.state().eta(static_cast<int>(i)), std::memory_order_relaxed);
  status_.t_s.store(t_s, std::memory_order_relaxed);
}

}  // namespace firmware::link
