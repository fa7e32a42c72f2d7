// MAVLink datagrams (firmware/link/mavlink_codec) on arbitrary bytes: never crashes, nothing of one datagram
// is kept for the next, every frame delivered is of a dialect-table message with a length it allows, and the
// decoders of the messages the link acts on read any such frame.
#include <cstddef>
#include <cstdint>

#include "firmware/link/mavlink_codec.hpp"
#include "firmware/link/mavlink_messages.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace mav = firmware::link::mav;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static mav::Parser parser;  // kept across inputs, as the link thread keeps it
  // The first byte splits the rest into datagrams of (1 + b) * 8 bytes at most, as a ground station's frames.
  const size_t chunk = size > 0 ? (1 + data[0]) * 8u : 1;
  size_t i = size > 0 ? 1 : 0;
  while (i < size) {
    const size_t n = size - i < chunk ? size - i : chunk;
    uint64_t delivered = 0;
    const uint64_t before = parser.frames();
    parser.feed_datagram(data + i, n, [&](const mav::Frame& f) {
      ++delivered;
      const mav::MessageInfo* m = mav::find_message(f.msgid);
      rov_fuzz::require(m != nullptr, "frame of an id outside the table");
      rov_fuzz::require(f.version == 1 || f.version == 2, "version");
      if (f.version == 1) rov_fuzz::require(f.len == m->min_len, "v1 length");
      switch (f.msgid) {
        case mav::Heartbeat::kId: {
          mav::Heartbeat x;
          mav::decode(f, x);
          break;
        }
        case mav::ManualControl::kId: {
          mav::ManualControl x;
          mav::decode(f, x);
          break;
        }
        case mav::CommandLong::kId: {
          mav::CommandLong x;
          mav::decode(f, x);
          break;
        }
        case mav::SetAttitudeTarget::kId: {
          mav::SetAttitudeTarget x;
          mav::decode(f, x);
          break;
        }
        case mav::SetPositionTargetLocalNed::kId: {
          mav::SetPositionTargetLocalNed x;
          mav::decode(f, x);
          break;
        }
        default:
          break;
      }
    });
    rov_fuzz::require(parser.frames() == before + delivered, "frames not counted once");
    // The datagram's end left nothing behind: a whole frame fed now comes out by itself.
    uint8_t out[mav::kMaxFrame];
    mav::FrameHeader h;
    const size_t k = mav::pack(h, mav::Heartbeat{}, out);
    uint64_t got = 0;
    parser.feed_datagram(out, k, [&](const mav::Frame& f) { got += f.msgid == mav::Heartbeat::kId; });
    rov_fuzz::require(got == 1, "a datagram's bytes held back the next one");
    i += n;
  }
  return 0;
}
