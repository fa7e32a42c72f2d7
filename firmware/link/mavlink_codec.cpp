#include "firmware/link/mavlink_codec.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>

namespace firmware::link::mav {

uint16_t crc_accumulate(uint8_t b, uint16_t crc) noexcept {
  // MAVLink's reference formulation of CRC-16/MCRF4XX (checksum.h), one byte at a time.
  uint8_t tmp = b ^ static_cast<uint8_t>(crc & 0xff);
  tmp = static_cast<uint8_t>(tmp ^ (tmp << 4));
  return static_cast<uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

uint16_t crc_x25(const uint8_t* data, std::size_t n, uint16_t crc) noexcept {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

namespace {
// Every message of the dialects the parser checks (generated from node-mavlink's mappings; the header of the
// .inc names the source and version). Sorted by id: find_message bisects.
constexpr MessageInfo kMessages[] = {
#include "firmware/link/mavlink_dialect.inc"
};
static_assert(std::adjacent_find(std::begin(kMessages), std::end(kMessages),
                                 [](const MessageInfo& a, const MessageInfo& b) { return a.id >= b.id; }) ==
                  std::end(kMessages),
              "mavlink_dialect.inc must be sorted by id without repeats");
}  // namespace

const MessageInfo* find_message(uint32_t id) noexcept {
  const MessageInfo* m = std::lower_bound(std::begin(kMessages), std::end(kMessages), id,
                                          [](const MessageInfo& a, uint32_t v) { return a.id < v; });
  return m != std::end(kMessages) && m->id == id ? m : nullptr;
}

std::size_t message_count() noexcept {
  return std::size(kMessages);
}

const MessageInfo& message_at(std::size_t i) noexcept {
  return kMessages[i < std::size(kMessages) ? i : 0];
}

const char* drop_name(Drop d) noexcept {
  switch (d) {
    case Drop::kGarbage:
      return "garbage_bytes";
    case Drop::kBadCrc:
      return "bad_crc";
    case Drop::kUnknownId:
      return "unknown_id";
    case Drop::kBadLength:
      return "bad_length";
    case Drop::kSigned:
      return "signed";
    case Drop::kBadFlags:
      return "bad_flags";
    case Drop::kTruncated:
      return "truncated";
    case Drop::kCount:
      break;
  }
  return "unknown";
}

std::size_t encode_frame(const FrameHeader& h, uint32_t msgid, const uint8_t* payload,
                         std::size_t payload_len, uint8_t* out) noexcept {
  const MessageInfo* info = find_message(msgid);
  if (info == nullptr || payload_len > info->max_len) return 0;
  std::size_t len = payload_len;
  std::size_t k = 0;
  if (h.version == 1) {
    if (msgid > 0xff) return 0;
    if (len > info->min_len) len = info->min_len;  // v1 carries no extension fields
    out[k++] = kStxV1;
    out[k++] = static_cast<uint8_t>(len);
    out[k++] = h.seq;
    out[k++] = h.sysid;
    out[k++] = h.compid;
    out[k++] = static_cast<uint8_t>(msgid);
  } else {
    while (len > 1 && payload[len - 1] == 0) --len;  // v2: trailing zeros are implied; keep one byte
    out[k++] = kStxV2;
    out[k++] = static_cast<uint8_t>(len);
    out[k++] = 0;  // incompat_flags: unsigned
    out[k++] = 0;  // compat_flags
    out[k++] = h.seq;
    out[k++] = h.sysid;
    out[k++] = h.compid;
    out[k++] = static_cast<uint8_t>(msgid & 0xff);
    out[k++] = static_cast<uint8_t>((msgid >> 8) & 0xff);
    out[k++] = static_cast<uint8_t>((msgid >> 16) & 0xff);
  }
  if (len > 0) std::memcpy(out + k, payload, len);
  k += len;
  uint16_t crc = crc_x25(out + 1, k - 1);  // everything after STX
  crc = crc_accumulate(info->crc_extra, crc);
  out[k++] = static_cast<uint8_t>(crc & 0xff);
  out[k++] = static_cast<uint8_t>(crc >> 8);
  return k;
}

void Parser::consume(std::size_t k) noexcept {
  if (k >= n_) {
    n_ = 0;
    return;
  }
  std::memmove(buf_.data(), buf_.data() + k, n_ - k);
  n_ -= k;
}

void Parser::track_sequence(const Frame& f) noexcept {
  const auto id = static_cast<uint16_t>(f.sysid << 8 | f.compid);
  Sender* free_slot = nullptr;
  for (Sender& s : senders_) {
    if (s.used && s.id == id) {
      lost_ += static_cast<uint8_t>(f.seq - s.last_seq - 1);  // wraps at 256 like the sequence
      s.last_seq = f.seq;
      return;
    }
    if (!s.used && free_slot == nullptr) free_slot = &s;
  }
  if (free_slot != nullptr) *free_slot = Sender{id, f.seq, true};
}

bool Parser::step() noexcept {
  // Hunt for a start marker.
  if (buf_[0] != kStxV2 && buf_[0] != kStxV1) {
    std::size_t k = 1;
    while (k < n_ && buf_[k] != kStxV2 && buf_[k] != kStxV1) ++k;
    drops_[static_cast<std::size_t>(Drop::kGarbage)] += k;
    consume(k);
    return true;
  }
  const bool v2 = buf_[0] == kStxV2;
  const std::size_t header = v2 ? kHeaderV2 : kHeaderV1;
  if (n_ < header) {
    if (!at_end_) return false;
    ++drops_[static_cast<std::size_t>(Drop::kTruncated)];
    consume(1);
    return true;
  }
  const std::size_t len = buf_[1];
  const uint8_t incompat = v2 ? buf_[2] : 0;
  if (v2 && (incompat & ~kIncompatSigned) != 0) {
    ++drops_[static_cast<std::size_t>(Drop::kBadFlags)];
    consume(1);  // not a frame we can read: resync from the next byte
    return true;
  }
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = header + len + 2 + (is_signed ? kSignatureLen : 0);
  if (n_ < total) {
    if (n_ == buf_.size() || at_end_) {  // at a datagram's end no more bytes are coming: a false start
      ++drops_[static_cast<std::size_t>(Drop::kTruncated)];
      consume(1);
      return true;
    }
    return false;
  }
  const uint32_t msgid = v2 ? (static_cast<uint32_t>(buf_[7]) | static_cast<uint32_t>(buf_[8]) << 8 |
                               static_cast<uint32_t>(buf_[9]) << 16)
                            : buf_[5];
  const MessageInfo* info = find_message(msgid);
  if (info == nullptr) {
    // Not in the dialect table (another dialect, or a false start marker inside garbage): without CRC_EXTRA
    // its length cannot be trusted, so resync from the next byte. A false frame cannot hold the parser past
    // the end of its datagram (end_datagram).
    ++drops_[static_cast<std::size_t>(Drop::kUnknownId)];
    consume(1);
    return true;
  }
  uint16_t crc = crc_x25(buf_.data() + 1, header + len - 1);
  crc = crc_accumulate(info->crc_extra, crc);
  const uint16_t wire = static_cast<uint16_t>(buf_[header + len] | buf_[header + len + 1] << 8);
  if (crc != wire) {
    ++drops_[static_cast<std::size_t>(Drop::kBadCrc)];
    consume(1);  // the length byte may have been garbage: look for the next start marker
    return true;
  }
  if (is_signed) {
    ++drops_[static_cast<std::size_t>(Drop::kSigned)];
    consume(total);
    return true;
  }
  // v1 has no truncation and no extensions; a longer v2 payload (a newer dialect's extensions) is read up to
  // what we know.
  if (!v2 && len != info->min_len) {
    ++drops_[static_cast<std::size_t>(Drop::kBadLength)];
    consume(total);
    return true;
  }
  frame_.version = v2 ? 2 : 1;
  frame_.incompat_flags = incompat;
  frame_.compat_flags = v2 ? buf_[3] : 0;
  frame_.seq = buf_[v2 ? 4 : 2];
  frame_.sysid = buf_[v2 ? 5 : 3];
  frame_.compid = buf_[v2 ? 6 : 4];
  frame_.msgid = msgid;
  frame_.len = static_cast<uint8_t>(len);
  frame_.payload.fill(0);
  std::memcpy(frame_.payload.data(), buf_.data() + header, len);
  track_sequence(frame_);
  ++frames_;
  ready_ = true;
  consume(total);
  return true;
}

}  // namespace firmware::link::mav
