#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "robot/rtde/byte_io.hpp"
#include "test_util.hpp"

namespace wabench::rtde {
namespace {

using test::bits_of;
using test::from_bits;
using test::hex;

TEST(ByteWriter, WritesBigEndian) {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.put_u8(0xAB);
  w.put_u16(0x0102);
  w.put_u32(0x03040506);
  w.put_u64(0x0708090A0B0C0D0EULL);
  w.put_i32(-2);
  w.put_bool(true);
  w.put_string("Hi");
  EXPECT_EQ(out, hex("AB 0102 03040506 0708090A0B0C0D0E FFFFFFFE 01 4869"));
}

TEST(ByteWriter, DoubleIsIeee754BigEndian) {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.put_f64(500.0);
  w.put_f64(-2.0);
  EXPECT_EQ(out, hex("407F400000000000 C000000000000000"));
}

TEST(ByteWriter, AppendsAndPatches) {
  std::vector<std::uint8_t> out = hex("FF");
  ByteWriter w(out);
  w.put_u16(0);
  w.patch_u16(1, 0xBEEF);
  EXPECT_EQ(out, hex("FF BEEF"));
  EXPECT_THROW(w.patch_u16(2, 1), ProtocolError);
}

TEST(ByteReader, ReadsWhatWriterWrote) {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  w.put_u8(7);
  w.put_u16(65535);
  w.put_u32(std::numeric_limits<std::uint32_t>::max());
  w.put_u64(std::numeric_limits<std::uint64_t>::max());
  w.put_i32(std::numeric_limits<std::int32_t>::min());
  w.put_f64(-0.0);
  w.put_string("abc");
  ByteReader r(out);
  EXPECT_EQ(r.u8("a"), 7);
  EXPECT_EQ(r.u16("b"), 65535);
  EXPECT_EQ(r.u32("c"), std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(r.u64("d"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(r.i32("e"), std::numeric_limits<std::int32_t>::min());
  const double z = r.f64("f");
  EXPECT_TRUE(z == 0.0 && std::signbit(z));
  EXPECT_EQ(r.rest_as_string(), "abc");
  EXPECT_EQ(r.remaining(), 0U);
  EXPECT_NO_THROW(r.expect_end("all"));
}

TEST(ByteReader, NanPayloadIsBitExact) {
  for (const std::uint64_t pattern :
       {0x7FF8000000000123ULL, 0x7FF0000000000001ULL, 0xFFF4000000C0FFEEULL}) {
    std::vector<std::uint8_t> out;
    ByteWriter(out).put_f64(from_bits(pattern));
    ByteReader r(out);
    EXPECT_EQ(bits_of(r.f64("nan")), pattern);
  }
}

TEST(ByteReader, TruncationNamesTheItemAndDoesNotAdvance) {
  const std::vector<std::uint8_t> bytes = hex("00 01 02");
  ByteReader r(bytes);
  EXPECT_EQ(r.u8("first"), 0);
  try {
    r.u32("the frequency");
    FAIL() << "expected ProtocolError";
  } catch (const ProtocolError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("the frequency"), std::string::npos) << what;
    EXPECT_NE(what.find("need 4"), std::string::npos) << what;
  }
  EXPECT_EQ(r.position(), 1U);
  EXPECT_EQ(r.u16("rest"), 0x0102);
  EXPECT_THROW(r.u8("past end"), ProtocolError);
  EXPECT_THROW(r.f64("past end"), ProtocolError);
  EXPECT_THROW(r.u64("past end"), ProtocolError);
  EXPECT_THROW(r.i32("past end"), ProtocolError);
  EXPECT_THROW(r.bytes(1, "past end"), ProtocolError);
  EXPECT_EQ(r.string(0, "nothing"), "");
}

TEST(ByteReader, HugeCountDoesNotOverflowTheCheck) {
  const std::vector<std::uint8_t> bytes = hex("01 02");
  ByteReader r(bytes);
  r.u8("x");
  EXPECT_THROW(r.bytes(std::numeric_limits<std::size_t>::max(), "huge"), ProtocolError);
}

TEST(ByteReader, EmptySpanIsSafe) {
  ByteReader r(ByteSpan{});
  EXPECT_EQ(r.remaining(), 0U);
  EXPECT_THROW(r.u8("anything"), ProtocolError);
  EXPECT_EQ(r.rest_as_string(), "");
}

TEST(ByteReader, ExpectEndReportsTrailingBytes) {
  const std::vector<std::uint8_t> bytes = hex("01 02");
  ByteReader r(bytes);
  r.u8("x");
  EXPECT_THROW(r.expect_end("reply"), ProtocolError);
}

TEST(ByteSpan, SubspanIsBoundsChecked) {
  const std::vector<std::uint8_t> bytes = hex("01 02 03");
  const ByteSpan s(bytes);
  EXPECT_EQ(s.subspan(1, 2)[0], 2);
  EXPECT_EQ(s.subspan(3, 0).size(), 0U);
  EXPECT_THROW(s.subspan(2, 2), ProtocolError);
  EXPECT_THROW(s.subspan(4, 0), ProtocolError);
  EXPECT_THROW(s.subspan(1, std::numeric_limits<std::size_t>::max()), ProtocolError);
}

}  // namespace
}  // namespace wabench::rtde
