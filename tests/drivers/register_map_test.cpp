// Register decoding tables for every type and byte/word order, and minimal request grouping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "drivers/register_map.hpp"

namespace uvdose::drivers {
namespace {

using W = std::vector<std::uint16_t>;

// Bytes A B C D of 0x41200000 (float 10.0) and 0x12345678 as they travel in each order.
TEST(RegisterDecoding, ThirtyTwoBitOrdersTable) {
  struct Row {
    ByteOrder order;
    W words;
  };
  const Row rows[] = {{ByteOrder::abcd, {0x1234, 0x5678}},
                      {ByteOrder::cdab, {0x5678, 0x1234}},
                      {ByteOrder::badc, {0x3412, 0x7856}},
                      {ByteOrder::dcba, {0x7856, 0x3412}}};
  for (const auto& r : rows) {
    EXPECT_EQ(decode_registers(r.words, ValueType::uint32, r.order), 305419896.0) << to_string(r.order);
    EXPECT_EQ(decode_registers(r.words, ValueType::int32, r.order), 305419896.0) << to_string(r.order);
    EXPECT_EQ(encode_registers(305419896.0, ValueType::uint32, r.order), r.words) << to_string(r.order);
  }
  EXPECT_EQ(decode_registers(W{0x4120, 0x0000}, ValueType::float32, ByteOrder::abcd), 10.0);
  EXPECT_EQ(decode_registers(W{0x0000, 0x4120}, ValueType::float32, ByteOrder::cdab), 10.0);
  EXPECT_EQ(decode_registers(W{0x2041, 0x0000}, ValueType::float32, ByteOrder::badc), 10.0);
  EXPECT_EQ(decode_registers(W{0x0000, 0x2041}, ValueType::float32, ByteOrder::dcba), 10.0);
  EXPECT_EQ(decode_registers(W{0xFFFF, 0xFFFE}, ValueType::int32, ByteOrder::abcd), -2.0);
  EXPECT_EQ(decode_registers(W{0xFFFE, 0xFFFF}, ValueType::int32, ByteOrder::cdab), -2.0);
  EXPECT_EQ(decode_registers(W{0xFFFF, 0xFFFE}, ValueType::uint32, ByteOrder::abcd), 4294967294.0);
}

TEST(RegisterDecoding, SixteenBitTypesSwapBytesOnlyForBadcAndDcba) {
  EXPECT_EQ(decode_registers(W{0xFF85}, ValueType::int16, ByteOrder::abcd), -123.0);
  EXPECT_EQ(decode_registers(W{0xFF85}, ValueType::int16, ByteOrder::cdab), -123.0);
  EXPECT_EQ(decode_registers(W{0x85FF}, ValueType::int16, ByteOrder::badc), -123.0);
  EXPECT_EQ(decode_registers(W{0x85FF}, ValueType::int16, ByteOrder::dcba), -123.0);
  EXPECT_EQ(decode_registers(W{0xFF85}, ValueType::uint16, ByteOrder::abcd), 65413.0);
  EXPECT_EQ(decode_registers(W{0x3412}, ValueType::uint16, ByteOrder::badc), 0x1234);
}

TEST(RegisterDecoding, Float64WordOrderReversesAllFourWords) {
  // 1.0 = 0x3FF0000000000000
  EXPECT_EQ(decode_registers(W{0x3FF0, 0, 0, 0}, ValueType::float64, ByteOrder::abcd), 1.0);
  EXPECT_EQ(decode_registers(W{0, 0, 0, 0x3FF0}, ValueType::float64, ByteOrder::cdab), 1.0);
  EXPECT_EQ(decode_registers(W{0xF03F, 0, 0, 0}, ValueType::float64, ByteOrder::badc), 1.0);
  EXPECT_EQ(decode_registers(W{0, 0, 0, 0xF03F}, ValueType::float64, ByteOrder::dcba), 1.0);
  EXPECT_THROW(decode_registers(W{0, 0}, ValueType::float64, ByteOrder::abcd), std::invalid_argument);
}

TEST(RegisterDecoding, EncodeDecodeRoundTripsEveryTypeAndOrder) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (auto t : {ValueType::int16, ValueType::uint16, ValueType::int32, ValueType::uint32, ValueType::float32,
                 ValueType::float64}) {
    for (auto o : {ByteOrder::abcd, ByteOrder::cdab, ByteOrder::badc, ByteOrder::dcba}) {
      for (int i = 0; i < 200; ++i) {
        double v = u(rng);
        if (t == ValueType::int16) v = std::round(std::fmod(v, 32767.0));
        if (t == ValueType::uint16) v = std::round(std::fabs(std::fmod(v, 65535.0)));
        if (t == ValueType::int32) v = std::round(v);
        if (t == ValueType::uint32) v = std::round(std::fabs(v));
        if (t == ValueType::float32) v = static_cast<float>(v);
        const auto words = encode_registers(v, t, o);
        ASSERT_EQ(static_cast<int>(words.size()), register_count(t));
        EXPECT_EQ(decode_registers(words, t, o), v) << to_string(t) << " " << to_string(o);
      }
    }
  }
  EXPECT_EQ(encode_registers(70000, ValueType::uint16, ByteOrder::abcd), W{0xFFFF});  // clamped
}

TEST(RegisterDecoding, NamesRoundTrip) {
  EXPECT_EQ(byte_order_from_string("CDAB"), ByteOrder::cdab);
  EXPECT_FALSE(byte_order_from_string("cdab"));
  EXPECT_EQ(value_type_from_string("float64"), ValueType::float64);
  EXPECT_EQ(register_function_from_string("holding"), RegisterFunction::holding);
}

TEST(RequestPlan, ContiguousSpansShareOneRequest) {
  const auto plan = plan_requests({{RegisterFunction::input, 4, 2}, {RegisterFunction::input, 0, 2},
                                   {RegisterFunction::input, 2, 2}, {RegisterFunction::input, 6, 1}});
  ASSERT_EQ(plan.blocks.size(), 1u);
  EXPECT_EQ(plan.blocks[0].address, 0);
  EXPECT_EQ(plan.blocks[0].count, 7);
  EXPECT_EQ(plan.placements[0].offset, 4);
  EXPECT_EQ(plan.placements[1].offset, 0);
  EXPECT_EQ(plan.placements[3].offset, 6);
}

TEST(RequestPlan, GapsAndFunctionsSplitUnlessAGapIsAllowed) {
  const std::vector<RegisterSpan> spans = {{RegisterFunction::input, 0, 2},
                                           {RegisterFunction::input, 10, 2},
                                           {RegisterFunction::holding, 2, 1},
                                           {RegisterFunction::holding, 3, 2}};
  const auto plan = plan_requests(spans);
  EXPECT_EQ(plan.blocks.size(), 3u);
  const auto bridged = plan_requests(spans, kMaxRegistersPerRead, 8);
  ASSERT_EQ(bridged.blocks.size(), 2u);
  for (const auto& b : bridged.blocks)
    if (b.function == RegisterFunction::input) {
      EXPECT_EQ(b.count, 12);
    }
}

TEST(RequestPlan, NoRequestExceeds125RegistersAndTheCountIsMinimal) {
  // 100 contiguous float32 = 200 registers: two requests are the minimum (125 + 75).
  std::vector<RegisterSpan> spans;
  for (int i = 0; i < 100; ++i) spans.push_back({RegisterFunction::holding, 1000 + 2 * i, 2});
  const auto plan = plan_requests(spans);
  ASSERT_EQ(plan.blocks.size(), 2u);
  int total = 0;
  for (const auto& b : plan.blocks) {
    EXPECT_LE(b.count, kMaxRegistersPerRead);
    total += b.count;
  }
  EXPECT_EQ(total, 200);
  // No value straddles two requests: each span lies inside its block.
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const auto& p = plan.placements[i];
    EXPECT_LE(p.offset + spans[i].count, plan.blocks[p.block].count);
    EXPECT_EQ(plan.blocks[p.block].address + p.offset, spans[i].address);
  }
  // Overlapping spans (one register decoded two ways) cost nothing extra.
  const auto overlap = plan_requests({{RegisterFunction::input, 5, 2}, {RegisterFunction::input, 5, 1}});
  EXPECT_EQ(overlap.blocks.size(), 1u);
  EXPECT_EQ(overlap.blocks[0].count, 2);
}

}  // namespace
}  // namespace uvdose::drivers
