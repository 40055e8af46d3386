// Fuzz target: Modbus register decoding and request planning (drivers/register_map): every value
// type in every byte order decodes any register words, and encoding the value gives the same
// words back (NaN payloads aside); plan_requests on any spans keeps its promises (each span
// inside its block, blocks within the limit and the protocol's 16-bit address space).
// Input: bytes 0-1 the plan's limit and gap, then big-endian 16-bit words, also read as spans.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/register_map.hpp"

using namespace uvdose::drivers;

namespace {

constexpr ValueType kTypes[] = {ValueType::int16, ValueType::uint16, ValueType::int32,
                                ValueType::uint32, ValueType::float32, ValueType::float64};
constexpr ByteOrder kOrders[] = {ByteOrder::abcd, ByteOrder::cdab, ByteOrder::badc, ByteOrder::dcba};

void check_decoding(const std::vector<std::uint16_t>& words) {
  for (ValueType t : kTypes) {
    const auto n = static_cast<std::size_t>(register_count(t));
    for (std::size_t at = 0; at + n <= words.size() && at < 64; at += n) {
      const std::span<const std::uint16_t> value_words(words.data() + at, n);
      for (ByteOrder o : kOrders) {
        const double v = decode_registers(value_words, t, o);
        if (std::isnan(v)) continue;  // quiet NaNs need not keep their payload
        const auto back = encode_registers(v, t, o);
        if (!std::equal(back.begin(), back.end(), value_words.begin(), value_words.end())) __builtin_trap();
      }
    }
  }
}

void check_plan(const std::uint8_t* data, std::size_t size) {
  const int max_registers = 1 + data[0] % kMaxRegistersPerRead;
  const int max_gap = data[1] % 32;
  std::vector<RegisterSpan> spans;
  for (std::size_t i = 2; i + 3 <= size && spans.size() < 64; i += 3) {
    RegisterSpan s;
    s.function = data[i] & 1 ? RegisterFunction::holding : RegisterFunction::input;
    s.count = 1 + (data[i] >> 1) % (max_registers < 4 ? max_registers : 4);  // 1, 2 or 4 in real maps
    s.address = (data[i + 1] << 8 | data[i + 2]) % (65536 - s.count + 1);
    spans.push_back(s);
  }
  const RequestPlan plan = plan_requests(spans, max_registers, max_gap);
  if (plan.placements.size() != spans.size()) __builtin_trap();
  for (const auto& b : plan.blocks)
    if (b.count < 1 || b.count > max_registers || b.address < 0 || b.address + b.count > 65536) __builtin_trap();
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const auto& p = plan.placements[i];
    if (p.block >= plan.blocks.size()) __builtin_trap();
    const auto& b = plan.blocks[p.block];
    if (b.function != spans[i].function || b.address + p.offset != spans[i].address || p.offset < 0 ||
        p.offset + spans[i].count > b.count)
      __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  std::vector<std::uint16_t> words;
  for (std::size_t i = 2; i + 1 < size; i += 2) words.push_back(static_cast<std::uint16_t>(data[i] << 8 | data[i + 1]));
  check_decoding(words);
  check_plan(data, size);
  // The names of types and orders as a configuration spells them.
  const std::string text(reinterpret_cast<const char*>(data), size < 16 ? size : 16);
  if (auto t = value_type_from_string(text); t && to_string(*t) != text) __builtin_trap();
  if (auto o = byte_order_from_string(text); o && to_string(*o) != text) __builtin_trap();
  return 0;
}
