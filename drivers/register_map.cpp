// Register decoding and request planning for the Modbus drivers and the simulator.
#include "drivers/register_map.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <stdexcept>
#include <utility>

namespace uvdose::drivers {
namespace {

constexpr std::array<std::pair<RegisterFunction, std::string_view>, 2> kFunctions{{
    {RegisterFunction::holding, "holding"}, {RegisterFunction::input, "input"}}};
constexpr std::array<std::pair<ValueType, std::string_view>, 6> kTypes{{{ValueType::int16, "int16"},
                                                                        {ValueType::uint16, "uint16"},
                                                                        {ValueType::int32, "int32"},
                                                                        {ValueType::uint32, "uint32"},
                                                                        {ValueType::float32, "float32"},
                                                                        {ValueType::float64, "float64"}}};
constexpr std::array<std::pair<ByteOrder, std::string_view>, 4> kOrders{{{ByteOrder::abcd, "ABCD"},
                                                                         {ByteOrder::cdab, "CDAB"},
                                                                         {ByteOrder::badc, "BADC"},
                                                                         {ByteOrder::dcba, "DCBA"}}};

template <class E, std::size_t N>
std::string_view name_of(const std::array<std::pair<E, std::string_view>, N>& table, E value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}
template <class E, std::size_t N>
std::optional<E> lookup(const std::array<std::pair<E, std::string_view>, N>& table, std::string_view text) {
  for (const auto& [v, name] : table)
    if (name == text) return v;
  return std::nullopt;
}

bool words_reversed(ByteOrder o) { return o == ByteOrder::cdab || o == ByteOrder::dcba; }
bool bytes_swapped(ByteOrder o) { return o == ByteOrder::badc || o == ByteOrder::dcba; }
std::uint16_t swap_bytes(std::uint16_t w) { return static_cast<std::uint16_t>((w >> 8) | (w << 8)); }

// The value's bits, most significant word first, from the words as they travel.
std::uint64_t assemble(std::span<const std::uint16_t> words, ByteOrder order) {
  const std::size_t n = words.size();
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint16_t w = words[words_reversed(order) ? n - 1 - i : i];
    if (bytes_swapped(order)) w = swap_bytes(w);
    bits = (bits << 16) | w;
  }
  return bits;
}

std::vector<std::uint16_t> disassemble(std::uint64_t bits, int n, ByteOrder order) {
  std::vector<std::uint16_t> words(static_cast<std::size_t>(n));
  for (int i = n - 1; i >= 0; --i) {  // i: significance position, 0 = most significant
    std::uint16_t w = static_cast<std::uint16_t>(bits & 0xFFFFu);
    bits >>= 16;
    if (bytes_swapped(order)) w = swap_bytes(w);
    words[static_cast<std::size_t>(words_reversed(order) ? n - 1 - i : i)] = w;
  }
  return words;
}

template <class I>
I clamp_round(double v) {
  if (std::isnan(v)) return 0;
  const double lo = static_cast<double>(std::numeric_limits<I>::min());
  const double hi = static_cast<double>(std::numeric_limits<I>::max());
  return static_cast<I>(std::clamp(std::round(v), lo, hi));
}

}  // namespace

std::string_view to_string(RegisterFunction f) { return name_of(kFunctions, f); }
std::string_view to_string(ValueType t) { return name_of(kTypes, t); }
std::string_view to_string(ByteOrder o) { return name_of(kOrders, o); }
std::optional<RegisterFunction> register_function_from_string(std::string_view text) {
  return lookup(kFunctions, text);
}
std::optional<ValueType> value_type_from_string(std::string_view text) { return lookup(kTypes, text); }
std::optional<ByteOrder> byte_order_from_string(std::string_view text) { return lookup(kOrders, text); }

int register_count(ValueType t) {
  switch (t) {
    case ValueType::int16:
    case ValueType::uint16: return 1;
    case ValueType::int32:
    case ValueType::uint32:
    case ValueType::float32: return 2;
    case ValueType::float64: return 4;
  }
  return 1;
}

double decode_registers(std::span<const std::uint16_t> words, ValueType t, ByteOrder order) {
  if (static_cast<int>(words.size()) != register_count(t))
    throw std::invalid_argument("decode_registers: wrong number of registers");
  const std::uint64_t bits = assemble(words, order);
  switch (t) {
    case ValueType::int16: return static_cast<std::int16_t>(static_cast<std::uint16_t>(bits));
    case ValueType::uint16: return static_cast<std::uint16_t>(bits);
    case ValueType::int32: return static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
    case ValueType::uint32: return static_cast<std::uint32_t>(bits);
    case ValueType::float32: return std::bit_cast<float>(static_cast<std::uint32_t>(bits));
    case ValueType::float64: return std::bit_cast<double>(bits);
  }
  return 0;
}

std::vector<std::uint16_t> encode_registers(double value, ValueType t, ByteOrder order) {
  std::uint64_t bits = 0;
  switch (t) {
    case ValueType::int16: bits = static_cast<std::uint16_t>(clamp_round<std::int16_t>(value)); break;
    case ValueType::uint16: bits = clamp_round<std::uint16_t>(value); break;
    case ValueType::int32: bits = static_cast<std::uint32_t>(clamp_round<std::int32_t>(value)); break;
    case ValueType::uint32: bits = clamp_round<std::uint32_t>(value); break;
    case ValueType::float32: bits = std::bit_cast<std::uint32_t>(static_cast<float>(value)); break;
    case ValueType::float64: bits = std::bit_cast<std::uint64_t>(value); break;
  }
  return disassemble(bits, register_count(t), order);
}

RequestPlan plan_requests(const std::vector<RegisterSpan>& spans, int max_registers, int max_gap_registers) {
  if (max_registers < 1 || max_registers > kMaxRegistersPerRead)
    throw std::invalid_argument("plan_requests: max_registers outside [1, 125]");
  RequestPlan plan;
  plan.placements.resize(spans.size());
  std::vector<std::size_t> order(spans.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto& x = spans[a];
    const auto& y = spans[b];
    return std::tuple(x.function, x.address, x.count) < std::tuple(y.function, y.address, y.count);
  });
  for (std::size_t idx : order) {
    const RegisterSpan& s = spans[idx];
    if (s.count < 1 || s.count > max_registers)
      throw std::invalid_argument("plan_requests: span count outside [1, max_registers]");
    bool merged = false;
    if (!plan.blocks.empty()) {
      RegisterBlock& b = plan.blocks.back();
      const int end = b.address + b.count;
      const int new_end = std::max(end, s.address + s.count);
      if (b.function == s.function && s.address <= end + max_gap_registers && new_end - b.address <= max_registers) {
        b.count = new_end - b.address;
        merged = true;
      }
    }
    if (!merged) plan.blocks.push_back({s.function, s.address, s.count});
    plan.placements[idx] = {plan.blocks.size() - 1, s.address - plan.blocks.back().address};
  }
  return plan;
}

}  // namespace uvdose::drivers
