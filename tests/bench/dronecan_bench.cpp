// Encoding one 8-ESC RawCommand: commands → int14 payload → 3 frames with tail bytes and CRC (target < 200
// ns), against the same encoding written with std::vector buffers (a heap allocation per buffer and growth).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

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

namespace vec {

/// DroneCanEsc::build_command with a growing vector for the command array.
std::vector<int16_t> build_command(const dc::EscConfig& c, const std::vector<double>& u) {
  std::vector<int16_t> cmd;
  for (size_t i = 0; i < u.size(); ++i) {
    const size_t e = std::min<size_t>(c.esc_index[i], dc::kRawCommandMaxCmds - 1);
    if (cmd.size() < e + 1) cmd.resize(e + 1);
    double v = std::isfinite(u[i]) ? std::clamp(u[i], -1.0, 1.0) : 0.0;
    if (c.reversed[i]) v = -v;
    if (c.one_way[i]) v = std::max(v, 0.0);
    cmd[e] = static_cast<int16_t>(std::lround(v * dc::kRawCommandMax));
  }
  return cmd;
}

/// encode_raw_command: the same bit accumulator, bytes pushed back.
std::vector<uint8_t> encode_raw_command(const std::vector<int16_t>& cmd) {
  std::vector<uint8_t> out;
  uint64_t acc = 0;
  unsigned nbits = 0;
  for (int16_t c : cmd) {
    const auto v =
        static_cast<uint32_t>(std::clamp<int>(c, dc::kRawCommandMin, dc::kRawCommandMax)) & 0x3FFFu;
    acc = (acc << 14) | ((v & 0xFFu) << 6) | (v >> 8);
    nbits += 14;
    while (nbits >= 8) {
      nbits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> nbits));
    }
  }
  if (nbits > 0) out.push_back(static_cast<uint8_t>(acc << (8 - nbits)));
  return out;
}

/// split_transfer: CRC + payload as one byte stream, then 7 bytes and a tail byte per frame.
std::vector<hal::CanFrame> split_transfer(uint32_t can_id, uint64_t signature,
                                          const std::vector<uint8_t>& payload, uint8_t transfer_id) {
  std::vector<hal::CanFrame> frames;
  std::vector<uint8_t> stream;
  if (payload.size() > 7) {
    const uint16_t crc = dc::transfer_crc(signature, payload);
    stream.push_back(static_cast<uint8_t>(crc & 0xFF));
    stream.push_back(static_cast<uint8_t>(crc >> 8));
  }
  stream.insert(stream.end(), payload.begin(), payload.end());
  const size_t n_frames = (stream.size() + 6) / 7;
  for (size_t i = 0; i < n_frames; ++i) {
    hal::CanFrame f{};
    f.id = can_id & 0x1FFFFFFFu;
    f.extended = true;
    const size_t n = std::min<size_t>(7, stream.size() - 7 * i);
    std::copy_n(stream.begin() + static_cast<std::ptrdiff_t>(7 * i), n, f.data);
    f.data[n] = dc::make_tail(i == 0, i + 1 == n_frames, (i % 2) == 1, transfer_id);
    f.len = static_cast<uint8_t>(n + 1);
    frames.push_back(f);
  }
  return frames;
}

}  // namespace vec

static void BM_DroneCanRawCommand8Encode_StdVector(benchmark::State& state) {
  dc::EscConfig cfg;
  std::vector<double> u{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8};
  uint8_t tid = 0;
  for (auto _ : state) {
    const std::vector<uint8_t> p = vec::encode_raw_command(vec::build_command(cfg, u));
    const std::vector<hal::CanFrame> frames =
        vec::split_transfer(dc::message_can_id(8, dc::kRawCommandId, 10), dc::kRawCommandSignature, p, tid);
    tid = dc::next_transfer_id(tid);
    benchmark::DoNotOptimize(frames.data());
    u[0] = -u[0];
  }
}
BENCHMARK(BM_DroneCanRawCommand8Encode_StdVector);

/// Both encoders give the same frames (checked once per run, before timing): the baseline is the same work.
static bool same_frames_as_fixed() {
  dc::EscConfig cfg;
  const std::array<double, 8> ua{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8};
  const dc::RawCommand m = dc::DroneCanEsc::build_command(cfg, ua);
  std::array<uint8_t, dc::kRawCommandMaxBytes> p;
  const size_t len = dc::encode_raw_command(m, p);
  std::array<hal::CanFrame, dc::kMaxFramesPerTransfer> fixed;
  const size_t n = dc::split_transfer(dc::message_can_id(8, dc::kRawCommandId, 10), dc::kRawCommandSignature,
                                      std::span<const uint8_t>(p.data(), len), 5, fixed);
  const std::vector<hal::CanFrame> v =
      vec::split_transfer(dc::message_can_id(8, dc::kRawCommandId, 10), dc::kRawCommandSignature,
                          vec::encode_raw_command(vec::build_command(cfg, {ua.begin(), ua.end()})), 5);
  if (v.size() != n) return false;
  for (size_t i = 0; i < n; ++i) {
    if (v[i].id != fixed[i].id || v[i].len != fixed[i].len ||
        !std::equal(v[i].data, v[i].data + v[i].len, fixed[i].data))
      return false;
  }
  return true;
}
static const bool kVectorBaselineChecked = [] {
  if (!same_frames_as_fixed()) {
    std::fprintf(stderr, "dronecan_bench: the std::vector baseline does not encode the same frames\n");
    std::abort();
  }
  return true;
}();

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
