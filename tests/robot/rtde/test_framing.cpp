#include <gtest/gtest.h>

#include <random>

#include "robot/rtde/framing.hpp"
#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"
#include "test_util.hpp"

namespace wabench::rtde {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::hex;

// A realistic stream: handshake replies, a text message, and many data packages.
std::vector<Bytes> sample_packages() {
  std::vector<Bytes> packages;
  const auto add = [&packages](const auto& msg) {
    Bytes b;
    msg.encode(b);
    packages.push_back(b);
  };
  add(ProtocolVersionReply{true});
  add(UrcontrolVersionReply{5, 11, 4, 1234});
  add(SetupOutputsReply{1, {FieldType::kDouble, FieldType::kVector6d}});
  add(TextMessage{"joint 3 warm", "Controller", MessageLevel::kWarning});
  add(StartReply{true});
  const Recipe recipe(1, {{"timestamp", FieldType::kDouble}, {"actual_q", FieldType::kVector6d}});
  for (int i = 0; i < 200; ++i) {
    Bytes b;
    recipe.encode({0.002 * i, std::array<double, 6>{1.0 * i, 2, 3, 4, 5, 6}}, b);
    packages.push_back(b);
  }
  add(PauseReply{true});
  return packages;
}

Bytes concatenate(const std::vector<Bytes>& packages) {
  Bytes stream;
  for (const Bytes& p : packages) {
    stream.insert(stream.end(), p.begin(), p.end());
  }
  return stream;
}

// Feeds `stream` in chunks whose sizes come from `next_chunk` and drains after every feed.
template <typename NextChunk>
std::vector<Bytes> reassemble(const Bytes& stream, NextChunk next_chunk) {
  Framer framer;
  std::vector<Bytes> out;
  std::size_t pos = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min(next_chunk(), stream.size() - pos);
    framer.feed(ByteSpan{stream.data() + pos, n});
    pos += n;
    while (const auto package = framer.next()) {
      out.push_back(package->to_vector());
    }
  }
  EXPECT_EQ(framer.buffered(), 0U);
  return out;
}

TEST(Framer, AllAtOnceByteByByteAndRandomChunksAgree) {
  const std::vector<Bytes> packages = sample_packages();
  const Bytes stream = concatenate(packages);
  EXPECT_EQ(reassemble(stream, [&] { return stream.size(); }), packages);
  EXPECT_EQ(reassemble(stream, [] { return std::size_t{1}; }), packages);
  for (const std::uint64_t seed : {1ULL, 2ULL, 3ULL, 0xC0FFEEULL}) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::size_t> size(1, 150);
    EXPECT_EQ(reassemble(stream, [&] { return size(rng); }), packages) << "seed " << seed;
  }
}

TEST(Framer, IncompletePackageWaits) {
  Framer framer;
  framer.feed(hex("00"));
  EXPECT_FALSE(framer.next());
  framer.feed(hex("04 53"));
  EXPECT_FALSE(framer.next());
  EXPECT_EQ(framer.buffered(), 3U);
  framer.feed(hex("01 00 03"));
  const auto first = framer.next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->to_vector(), hex("00 04 53 01"));
  EXPECT_FALSE(framer.next());
  EXPECT_EQ(framer.buffered(), 2U);
  framer.feed(hex("50"));
  const auto second = framer.next();
  ASSERT_TRUE(second);
  EXPECT_EQ(second->to_vector(), hex("00 03 50"));
}

TEST(Framer, SpansStayValidUntilTheNextFeed) {
  Framer framer;
  framer.feed(hex("00 04 53 01 00 04 50 01"));
  const auto a = framer.next();
  const auto b = framer.next();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->to_vector(), hex("00 04 53 01"));
  EXPECT_EQ(b->to_vector(), hex("00 04 50 01"));
}

TEST(Framer, RejectsSizesBelowTheHeader) {
  for (const char* bad : {"00 00 53", "00 01 53", "00 02 53 00"}) {
    Framer framer;
    framer.feed(hex(bad));
    EXPECT_THROW(framer.next(), ProtocolError) << bad;
  }
}

TEST(Framer, RejectsSizesAboveTheMaximumAndStaysFailedUntilReset) {
  Framer framer(100);
  framer.feed(hex("00 64 55"));  // exactly 100 is fine, just incomplete
  EXPECT_FALSE(framer.next());
  framer.reset();
  framer.feed(hex("00 65"));  // 101: detected from the size field alone
  EXPECT_THROW(framer.next(), ProtocolError);
  framer.feed(hex("00 04 53 01"));
  EXPECT_THROW(framer.next(), ProtocolError);  // out of sync: keep refusing
  framer.reset();
  framer.feed(hex("00 04 53 01"));
  EXPECT_TRUE(framer.next());
}

TEST(Framer, ValidatesItsMaximum) {
  EXPECT_THROW(Framer(2), std::invalid_argument);
  EXPECT_THROW(Framer(65536), std::invalid_argument);
  EXPECT_EQ(Framer(3).max_package_size(), 3U);
  Framer smallest(3);
  smallest.feed(hex("00 03 53 00 03 50"));
  EXPECT_TRUE(smallest.next());
  EXPECT_TRUE(smallest.next());
  EXPECT_FALSE(smallest.next());
}

TEST(Framer, LargestPackage) {
  Bytes big(65535, 0x41);
  big[0] = 0xFF;
  big[1] = 0xFF;
  Framer framer;
  framer.feed(big);
  const auto p = framer.next();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->size(), 65535U);
}

TEST(Framer, EmptyFeedIsHarmless) {
  Framer framer;
  framer.feed(ByteSpan{});
  EXPECT_FALSE(framer.next());
  EXPECT_EQ(framer.buffered(), 0U);
}

}  // namespace
}  // namespace wabench::rtde
