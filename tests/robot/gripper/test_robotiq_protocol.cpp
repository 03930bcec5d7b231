// The Robotiq URCap socket protocol: golden request lines, server-side parsing of every request
// form, client-side reply framing (whole, byte by byte, coalesced, without a final newline),
// and the 2F-140's affine FOR and SPE maps.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "robot/gripper/robotiq_protocol.hpp"

namespace wabench::gripper {
namespace {

using Kind = RobotiqReply::Kind;

TEST(RobotiqProtocol, VariableNamesRoundTrip) {
  for (std::size_t i = 0; i < kRobotiqVarCount; ++i) {
    const auto var = static_cast<RobotiqVar>(i);
    EXPECT_EQ(var_name(var).size(), 3U);
    EXPECT_EQ(parse_var(var_name(var)), var);
  }
  EXPECT_EQ(parse_var("ADR"), RobotiqVar::kArd);  // the URCap preamble's ARD, by its other name
  EXPECT_FALSE(parse_var("pos").has_value());     // case matters
  EXPECT_FALSE(parse_var("POSX").has_value());
  EXPECT_TRUE(is_writable(RobotiqVar::kPos));
  EXPECT_FALSE(is_writable(RobotiqVar::kObj));
}

TEST(RobotiqProtocol, GoldenRequestLines) {
  const SetPair go[] = {{RobotiqVar::kPos, 255},
                        {RobotiqVar::kSpe, 128},
                        {RobotiqVar::kFor, 50},
                        {RobotiqVar::kGto, 1}};
  EXPECT_EQ(format_set(go, 4), "SET POS 255 SPE 128 FOR 50 GTO 1\n");
  const SetPair act[] = {{RobotiqVar::kAct, 1}};
  EXPECT_EQ(format_set(act, 1), "SET ACT 1\n");
  EXPECT_EQ(format_get(RobotiqVar::kObj), "GET OBJ\n");
  EXPECT_EQ(format_value(RobotiqVar::kFlt, 14), "FLT 14\n");
  EXPECT_EQ(kAckText, "ack");
}

TEST(RobotiqProtocol, ParsesRequests) {
  const RobotiqRequest get = parse_request("GET STA");
  ASSERT_EQ(get.kind, RobotiqRequest::Kind::kGet);
  EXPECT_EQ(get.get, RobotiqVar::kSta);
  EXPECT_EQ(parse_request("GET PRE\r").kind, RobotiqRequest::Kind::kGet);  // CRLF sender

  const RobotiqRequest set = parse_request("SET POS 255 SPE 128 FOR 50 GTO 1");
  ASSERT_EQ(set.kind, RobotiqRequest::Kind::kSet);
  ASSERT_EQ(set.set_count, 4U);
  EXPECT_EQ(set.sets[0].var, RobotiqVar::kPos);
  EXPECT_EQ(set.sets[0].value, 255);
  EXPECT_EQ(set.sets[2].var, RobotiqVar::kFor);
  EXPECT_EQ(set.sets[2].value, 50);
  EXPECT_EQ(set.sets[3].var, RobotiqVar::kGto);

  for (const char* bad : {"", "GET", "GET XYZ", "GET POS 3", "SET", "SET POS", "SET POS x",
                          "SET POS 256", "SET POS -1", "SET OBJ 1", "SET STA 3", "PUT POS 1",
                          "get pos", "SET POS 1 GTO", "SET A 1 B 2 C 3 D 4 E 5 F 6 G 7 H 8 I 9"}) {
    EXPECT_EQ(parse_request(bad).kind, RobotiqRequest::Kind::kInvalid) << '"' << bad << '"';
  }
  std::string nine = "SET";
  for (int i = 0; i < 9; ++i) nine += " POS 1";
  EXPECT_EQ(parse_request(nine).kind, RobotiqRequest::Kind::kInvalid);  // over kMaxSetPairs
}

TEST(RobotiqProtocol, ParsesReplies) {
  RobotiqReply r = parse_reply("ack");
  EXPECT_EQ(r.kind, Kind::kAck);
  EXPECT_EQ(r.length, 3U);
  r = parse_reply("ack\r\n");
  EXPECT_EQ(r.kind, Kind::kAck);
  EXPECT_EQ(r.length, 5U);
  r = parse_reply("\nack");  // a newline left over from the previous reply
  EXPECT_EQ(r.kind, Kind::kAck);
  EXPECT_EQ(r.length, 4U);

  r = parse_reply("POS 182\n");
  ASSERT_EQ(r.kind, Kind::kValue);
  EXPECT_EQ(r.var, RobotiqVar::kPos);
  EXPECT_EQ(r.value, 182);
  EXPECT_EQ(r.length, 8U);
  r = parse_reply("FLT 00\r\n");
  ASSERT_EQ(r.kind, Kind::kValue);
  EXPECT_EQ(r.value, 0);

  // A value without its newline: a prefix until the line is known to be quiet.
  EXPECT_EQ(parse_reply("POS 18").kind, Kind::kIncomplete);
  r = parse_reply("POS 18", /*end_of_data=*/true);
  ASSERT_EQ(r.kind, Kind::kValue);
  EXPECT_EQ(r.value, 18);
  EXPECT_EQ(r.length, 6U);

  for (const char* partial : {"", "\n", "a", "ac", "P", "PO", "POS", "POS "}) {
    EXPECT_EQ(parse_reply(partial).kind, Kind::kIncomplete) << '"' << partial << '"';
  }
  for (const char* bad : {"?", "?\n", "nak", "POS x\n", "pos 1\n", "POS 1 2\n", "XYZ 1\n", "POS1\n",
                          "POS 1234567\n"}) {
    EXPECT_EQ(parse_reply(bad).kind, Kind::kInvalid) << '"' << bad << '"';
  }
  EXPECT_EQ(parse_reply("ac", true).kind, Kind::kInvalid);
}

TEST(RobotiqProtocol, FramesRepliesFedByteByByteAndCoalesced) {
  const std::string stream = "ackOBJ 2\nack\nSTA 3\n";
  // Byte by byte: every prefix is incomplete until a reply is whole.
  std::string buffer;
  std::vector<RobotiqReply> replies;
  for (const char c : stream) {
    buffer += c;
    const RobotiqReply r = parse_reply(buffer);
    ASSERT_NE(r.kind, Kind::kInvalid) << buffer;
    if (r.kind != Kind::kIncomplete) {
      replies.push_back(r);
      buffer.erase(0, r.length);
    }
  }
  ASSERT_EQ(replies.size(), 4U);
  EXPECT_EQ(replies[0].kind, Kind::kAck);
  EXPECT_EQ(replies[1].var, RobotiqVar::kObj);
  EXPECT_EQ(replies[1].value, 2);
  EXPECT_EQ(replies[2].kind, Kind::kAck);
  EXPECT_EQ(replies[3].value, 3);
  EXPECT_EQ(buffer, "");

  // All at once: the same replies in order.
  buffer = stream;
  for (const RobotiqReply& expected : replies) {
    const RobotiqReply r = parse_reply(buffer);
    EXPECT_EQ(r.kind, expected.kind);
    EXPECT_EQ(r.value, expected.value);
    buffer.erase(0, r.length);
  }
  // The newline after the second ack goes with the ack here, byte by byte with the next reply.
  EXPECT_EQ(buffer, "");
}

}  // namespace
}  // namespace wabench::gripper

namespace wabench::gripper {
namespace {

constexpr RegisterScale kForce{k2F140MinForce_N, k2F140MaxForce_N};
constexpr RegisterScale kSpeed{k2F140MinSpeed_m_per_s, k2F140MaxSpeed_m_per_s};

// The 2F-140's affine maps: FOR 0 is 10 N, not 0, so a linear map from 0 would ask 100 N as
// FOR 204 (about 102 N) instead of FOR 200.
TEST(RobotiqScale, ForceAndSpeedMapsAreAffine) {
  EXPECT_EQ(register_from_value(10.0, kForce), 0);
  EXPECT_EQ(register_from_value(125.0, kForce), 255);
  EXPECT_EQ(register_from_value(100.0, kForce), 200);  // 255 * 90 / 115 = 199.57
  EXPECT_EQ(register_from_value(67.5, kForce), 128);   // 127.5, rounded half away from zero
  EXPECT_DOUBLE_EQ(value_from_register(0, kForce), 10.0);
  EXPECT_DOUBLE_EQ(value_from_register(255, kForce), 125.0);
  EXPECT_NEAR(value_from_register(200, kForce), 100.196, 1e-3);
  EXPECT_EQ(register_from_value(0.03, kSpeed), 0);
  EXPECT_EQ(register_from_value(0.25, kSpeed), 255);
  EXPECT_EQ(register_from_value(0.1, kSpeed), 81);  // 255 * 0.07 / 0.22 = 81.1
  EXPECT_DOUBLE_EQ(value_from_register(255, kSpeed), 0.25);
}

TEST(RobotiqScale, ClampsAndRoundTripsEveryRegister) {
  EXPECT_EQ(register_from_value(5.0, kForce), 0);
  EXPECT_EQ(register_from_value(0.0, kForce), 0);
  EXPECT_EQ(register_from_value(500.0, kForce), 255);
  EXPECT_EQ(register_from_value(std::nan(""), kForce), 0);
  EXPECT_EQ(register_from_value(0.001, kSpeed), 0);
  EXPECT_DOUBLE_EQ(value_from_register(-3, kForce), 10.0);
  EXPECT_DOUBLE_EQ(value_from_register(300, kForce), 125.0);
  for (int reg = 0; reg <= 255; ++reg) {
    EXPECT_EQ(register_from_value(value_from_register(reg, kForce), kForce), reg);
    EXPECT_EQ(register_from_value(value_from_register(reg, kSpeed), kSpeed), reg);
  }
  // A force within half a register of one maps to it.
  const double half_N = 0.5 * (k2F140MaxForce_N - k2F140MinForce_N) / 255.0;
  EXPECT_EQ(register_from_value(value_from_register(100, kForce) + 0.9 * half_N, kForce), 100);
  EXPECT_EQ(register_from_value(value_from_register(100, kForce) - 0.9 * half_N, kForce), 100);
}

}  // namespace
}  // namespace wabench::gripper
