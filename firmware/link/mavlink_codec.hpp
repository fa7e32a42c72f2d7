#pragma once
/// MAVLink framing: v2 (STX 0xFD) and v1 (0xFE) frames, X.25 CRC with each message's CRC_EXTRA, v2 payload
/// truncation of trailing zeros, and a streaming parser that resynchronises after garbage and counts what it
/// drops. Pure and allocation-free (fixed buffers). Spec: https://mavlink.io/en/guide/serialization.html.
/// Signing (incompat flag 0x01) is out of scope: signed frames are rejected and counted, never trusted.
#include <array>
#include <cstddef>
#include <cstdint>

namespace firmware::link::mav {

inline constexpr uint8_t kStxV2 = 0xFD;
inline constexpr uint8_t kStxV1 = 0xFE;
inline constexpr uint8_t kIncompatSigned = 0x01;
inline constexpr std::size_t kHeaderV2 = 10;  ///< STX len incompat compat seq sys comp msgid(3)
inline constexpr std::size_t kHeaderV1 = 6;   ///< STX len seq sys comp msgid
inline constexpr std::size_t kSignatureLen = 13;
inline constexpr std::size_t kMaxPayload = 255;
inline constexpr std::size_t kMaxFrame = kHeaderV2 + kMaxPayload + 2 + kSignatureLen;

/// CRC-16/MCRF4XX ("X.25" in MAVLink's docs): poly 0x1021 reflected, init 0xFFFF, no final xor.
[[nodiscard]] uint16_t crc_accumulate(uint8_t b, uint16_t crc) noexcept;
[[nodiscard]] uint16_t crc_x25(const uint8_t* data, std::size_t n, uint16_t crc = 0xFFFF) noexcept;

/// What the codec must know about a message id: CRC_EXTRA (from the field list, common.xml) and the
/// payload length without (min) and with (max) extension fields.
struct MessageInfo {
  uint32_t id;
  uint8_t crc_extra;
  uint8_t min_len;
  uint8_t max_len;
  const char* name;
};
/// Every message of common.xml and ardupilotmega.xml (with the dialects they include; mavlink_dialect.inc
/// names them): the parser checks and skips whole any of these, handled or not. Null for any other id.
[[nodiscard]] const MessageInfo* find_message(uint32_t id) noexcept;
/// The table behind find_message, in id order (tests walk it).
[[nodiscard]] std::size_t message_count() noexcept;
[[nodiscard]] const MessageInfo& message_at(std::size_t i) noexcept;

struct Frame {
  uint8_t version = 2;  ///< 1 or 2
  uint8_t incompat_flags = 0, compat_flags = 0;
  uint8_t seq = 0, sysid = 0, compid = 0;
  uint32_t msgid = 0;
  uint8_t len = 0;  ///< bytes on the wire (v2: possibly truncated)
  /// Zero-filled past `len` up to the message's max_len: decoders read the full struct.
  std::array<uint8_t, kMaxPayload> payload{};
};

struct FrameHeader {
  uint8_t seq = 0, sysid = 1, compid = 1;
  uint8_t version = 2;  ///< 1: v1 frame (message id must be < 256, no extensions sent)
};

/// Encodes one frame into out (at least kMaxFrame bytes). payload_len is the full (untruncated) length;
/// v2 drops trailing zero bytes (at least one byte is kept). Returns the frame length, 0 for an unknown id,
/// a v1 frame of an id > 255, or payload_len > max_len.
[[nodiscard]] std::size_t encode_frame(const FrameHeader& h, uint32_t msgid, const uint8_t* payload,
                                       std::size_t payload_len, uint8_t* out) noexcept;

/// Why bytes or frames were dropped. kCount is the array size.
enum class Drop : uint8_t {
  kGarbage = 0,  ///< bytes before a start marker (counted per byte)
  kBadCrc,       ///< checksum mismatch (resync from the byte after the start marker)
  kUnknownId,    ///< an id outside the dialect table: its CRC cannot be checked (resync from the next byte)
  kBadLength,    ///< a v1 frame whose payload length is not its message's
  kSigned,       ///< v2 signed frame (signing not supported)
  kBadFlags,     ///< unknown incompatibility flags
  kTruncated,    ///< a start marker whose frame did not fit in what was left of its datagram
  kCount
};
[[nodiscard]] const char* drop_name(Drop d) noexcept;

/// Frame parser, one per receiving thread. Over UDP every datagram carries whole frames (feed_datagram):
/// bytes left at a datagram's end cannot start a frame, so a false start marker (a 0xFD/0xFE inside another
/// frame or garbage) never waits for bytes of later datagrams. feed() is the streaming form for byte links
/// (any split).
class Parser {
 public:
  /// Feeds bytes; calls on_frame(const Frame&) for each good frame in order.
  template <class F>
  void feed(const uint8_t* data, std::size_t n, F&& on_frame) noexcept {
    for (std::size_t i = 0; i < n; ++i) {
      buf_[n_++] = data[i];
      drain(on_frame);
    }
  }
  /// The end of a datagram: whatever is buffered is parsed as all there is (a start marker whose frame
  /// does not fit is counted kTruncated and the bytes after it are searched again); the buffer ends empty.
  template <class F>
  void end_datagram(F&& on_frame) noexcept {
    at_end_ = true;
    drain(on_frame);
    at_end_ = false;
  }
  /// One whole datagram: feed, then end_datagram.
  template <class F>
  void feed_datagram(const uint8_t* data, std::size_t n, F&& on_frame) noexcept {
    feed(data, n, on_frame);
    end_datagram(on_frame);
  }

  [[nodiscard]] uint64_t frames() const noexcept { return frames_; }
  [[nodiscard]] uint64_t dropped(Drop d) const noexcept { return drops_[static_cast<std::size_t>(d)]; }
  /// Frames missing according to the senders' sequence numbers (per sysid/compid, up to 8 senders).
  [[nodiscard]] uint64_t lost() const noexcept { return lost_; }

 private:
  /// Tries to make progress at the start of the buffer; true if it consumed bytes or produced a frame.
  bool step() noexcept;
  void consume(std::size_t k) noexcept;
  template <class F>
  void drain(F& on_frame) noexcept {
    while (n_ > 0 && step()) {
      if (ready_) {
        ready_ = false;
        on_frame(static_cast<const Frame&>(frame_));
      }
    }
  }
  void track_sequence(const Frame& f) noexcept;

  std::array<uint8_t, kMaxFrame> buf_{};
  std::size_t n_ = 0;
  Frame frame_{};
  bool ready_ = false;
  bool at_end_ = false;  ///< inside end_datagram: no more bytes are coming
  uint64_t frames_ = 0, lost_ = 0;
  std::array<uint64_t, static_cast<std::size_t>(Drop::kCount)> drops_{};
  struct Sender {
    uint16_t id = 0;  ///< sysid << 8 | compid
    uint8_t last_seq = 0;
    bool used = false;
  };
  std::array<Sender, 8> senders_{};
};

}  // namespace firmware::link::mav
