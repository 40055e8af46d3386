// Declarative Modbus register maps (in the spirit of telegraf's Modbus input): value types,
// byte and word orders, decoding and encoding of register words, and grouping of the channels'
// registers into as few read requests as the map allows.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace uvdose::drivers {

enum class RegisterFunction { holding, input };  // FC 3 and FC 4
enum class ValueType { int16, uint16, int32, uint32, float32, float64 };
// Letters name the bytes of the value from most to least significant (A first) in the order they
// travel on the wire. For 64-bit values the two rules generalise: CDAB reverses the order of all
// words, BADC swaps the bytes inside each word, DCBA does both (as pymodbus's word/byte order).
enum class ByteOrder { abcd, cdab, badc, dcba };

std::string_view to_string(RegisterFunction f);
std::string_view to_string(ValueType t);
std::string_view to_string(ByteOrder o);
std::optional<RegisterFunction> register_function_from_string(std::string_view text);
std::optional<ValueType> value_type_from_string(std::string_view text);
std::optional<ByteOrder> byte_order_from_string(std::string_view text);  // "ABCD" ... "DCBA"

// Number of 16-bit registers a value of type `t` occupies.
int register_count(ValueType t);

// `words` holds exactly register_count(t) registers as received. Integers convert exactly.
double decode_registers(std::span<const std::uint16_t> words, ValueType t, ByteOrder order);
// Inverse of decode_registers (integers are rounded and clamped to the type's range).
std::vector<std::uint16_t> encode_registers(double value, ValueType t, ByteOrder order);

// The Modbus protocol limit of registers per read request.
inline constexpr int kMaxRegistersPerRead = 125;

struct RegisterSpan {
  RegisterFunction function = RegisterFunction::input;
  int address = 0;  // 0-based protocol address
  int count = 1;
};

struct RegisterBlock {
  RegisterFunction function = RegisterFunction::input;
  int address = 0;
  int count = 0;
};

struct RequestPlan {
  std::vector<RegisterBlock> blocks;
  // For each requested span (same index): the block that holds it and its offset in the block.
  struct Placement {
    std::size_t block = 0;
    int offset = 0;
  };
  std::vector<Placement> placements;
};

// Fewest requests that read every span: spans of one function are merged while they touch or
// overlap (or leave a gap of at most `max_gap_registers`, which then is read and ignored) and the
// block stays within `max_registers`. Greedy left to right, which is optimal for this problem.
RequestPlan plan_requests(const std::vector<RegisterSpan>& spans, int max_registers = kMaxRegistersPerRead,
                          int max_gap_registers = 0);

}  // namespace uvdose::drivers
