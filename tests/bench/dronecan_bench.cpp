// Encoding one 8-ESC RawCommand: commands → int14 payload → 3 frames with tail bytes and CRC (target < 200
// ns).
#include <benchmark/benchmark.h>

#include "drivers/dronecan/codec.hpp"
#include "drivers/dronecan/esc.hpp"
#include "drivers/dronecan/transport.hpp"

namespace dc = drivers::dronecan;

static void BM_DroneCanRawCommand8Encode(benchmark::State& state) {
  dc::EscConfig cfg;
  std::array<double, 8> u{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8};
  uint8_t tid = 0;
  for (auto _ : state) {
    const dc::RawCommand m = dc::DroneCanEsc::build_command(cfg, u);
    std::array<uint8_t, dc::kRawCommandMaxBytes> p;
    const size_t len = dc::encode_raw_command(m, p);
    std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> frames;
    const size_t n =
        dc::split_transfer(dc::message_can_id(8, dc::kRawCommandId, 10), dc::kRawCommandSignature,
                           std::span<const uint8_t>(p.data(), len), tid, frames);
    tid = dc::next_transfer_id(tid);
    benchmark::DoNotOptimize(frames);
    benchmark::DoNotOptimize(n);
    u[0] = -u[0];
  }
}
BENCHMARK(BM_DroneCanRawCommand8Encode);

static void BM_DroneCanStatusReassemble(benchmark::State& state) {
  dc::EscStatus s;
  s.rpm = 1234;
  std::array<uint8_t, dc::kEscStatusBytes> p;
  (void)dc::encode_esc_status(s, p);
  dc::Reassembler rx;
  (void)rx.subscribe(dc::kEscStatusId, dc::kEscStatusSignature);
  std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> f;
  int64_t t = 0;
  uint8_t tid = 0;
  for (auto _ : state) {
    const size_t n =
        dc::split_transfer(dc::message_can_id(16, dc::kEscStatusId, 20), dc::kEscStatusSignature, p, tid, f);
    tid = dc::next_transfer_id(tid);
    dc::RxResult r = dc::RxResult::kInProgress;
    for (size_t i = 0; i < n; ++i) r = rx.feed(f[i], t += 1000);
    dc::EscStatus out;
    benchmark::DoNotOptimize(dc::decode_esc_status(rx.transfer().payload, out));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DroneCanStatusReassemble);
