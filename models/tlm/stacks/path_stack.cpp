#include "tlm/stacks/path_stack.h"

#include <stdexcept>
#include <string>

namespace rbsim::tlm {

namespace {

std::size_t digit_bytes(int path_length) {
  return static_cast<std::size_t>((2 * path_length + 7) / 8);
}

// The digit count is at most kMaxPathLength (6 bits); the top bit holds `declined`.
constexpr int kDeclinedBit = 0x80;

}  // namespace

std::size_t path_entry_bytes(int path_length, int max_depth, const ArithFormat& format) {
  if (!valid_path_length(path_length))
    throw std::invalid_argument("path stack: path_length " + std::to_string(path_length) +
                                " outside the " + std::to_string(kMaxPathLength) +
                                " digits of an entry");
  if (max_depth < 0 || max_depth > 255)
    throw std::invalid_argument("path stack: max_depth " + std::to_string(max_depth) +
                                " does not fit the 8-bit depth field");
  return digit_bytes(path_length) + 3 + static_cast<std::size_t>(EntryNumbers::bytes_of(format));
}

void encode_path_entry(const PathEntry& entry, int path_length, const ArithFormat& format,
                       std::uint8_t* out) {
  const std::size_t nd = digit_bytes(path_length);
  for (std::size_t b = 0; b < nd; ++b) out[b] = static_cast<std::uint8_t>(entry.digits >> (8 * b));
  out[nd] = static_cast<std::uint8_t>(entry.ndigits | (entry.declined ? kDeclinedBit : 0));
  out[nd + 1] = static_cast<std::uint8_t>(entry.depth);
  out[nd + 2] = static_cast<std::uint8_t>(entry.pl);
  EntryNumbers{format}.encode(entry.t_near, out + nd + 3, EntryNumbers::Rounding::down);
}

PathEntry decode_path_entry(const std::uint8_t* in, int path_length, const ArithFormat& format) {
  const std::size_t nd = digit_bytes(path_length);
  PathEntry e;
  for (std::size_t b = 0; b < nd; ++b) e.digits |= static_cast<std::uint64_t>(in[b]) << (8 * b);
  e.ndigits = in[nd] & ~kDeclinedBit;
  e.declined = (in[nd] & kDeclinedBit) != 0;
  e.depth = in[nd + 1];
  e.pl = in[nd + 2];
  e.t_near = EntryNumbers{format}.decode(in + nd + 3);
  return e;
}

PathEntry path_entry_value(const PathEntry& entry, const ArithFormat& format) {
  PathEntry e = entry;
  e.t_near = EntryNumbers{format}.round(entry.t_near, EntryNumbers::Rounding::down);
  return e;
}

void PathStack::configure(int path_length, int max_depth, const ArithFormat& format) {
  set_entry_bytes(path_entry_bytes(path_length, max_depth, format));
  path_length_ = path_length;
  format_ = format;
}

}  // namespace rbsim::tlm
