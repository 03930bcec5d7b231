// Golden bytes for every package type in both directions, and malformed input for every decoder.

#include <gtest/gtest.h>

#include <functional>

#include "robot/rtde/packages.hpp"
#include "test_util.hpp"

namespace wabench::rtde {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::ascii;
using test::cat;
using test::hex;
using test::to_hex;

template <typename T>
Bytes encoded(const T& msg) {
  Bytes out;
  msg.encode(out);
  return out;
}

// Decodes with T and encodes again, so one comparison checks both directions of the codec.
template <typename T>
Bytes reencode(ByteSpan package) {
  return encoded(T::decode(package));
}

struct Golden {
  const char* name;
  Bytes bytes;
  std::function<Bytes(ByteSpan)> roundtrip;  // decode with the matching decoder, encode again
  bool fixed_layout;                         // a shortened/lengthened payload is always invalid
};

template <typename T>
Golden golden(const char* name, Bytes bytes, bool fixed_layout) {
  return {name, std::move(bytes), &reencode<T>, fixed_layout};
}

std::vector<Golden> all_goldens() {
  return {
      golden<ProtocolVersionRequest>("version request", hex("00 05 56 00 02"), true),
      golden<ProtocolVersionReply>("version reply", hex("00 04 56 01"), true),
      golden<UrcontrolVersionRequest>("urcontrol request", hex("00 03 76"), true),
      golden<UrcontrolVersionReply>("urcontrol reply",
                                    hex("00 13 76 00000005 0000000B 00000004 000004D2"), true),
      golden<TextMessage>("text message", hex("00 0C 4D 02 6869 04 52544445 02"), true),
      golden<SetupOutputsRequest>(
          "setup outputs request",
          cat({hex("00 1D 4F 407F400000000000"), ascii("timestamp,actual_q")}), false),
      golden<SetupOutputsReply>("setup outputs reply",
                                cat({hex("00 13 4F 01"), ascii("DOUBLE,VECTOR6D")}), false),
      golden<SetupInputsRequest>("setup inputs request",
                                 cat({hex("00 1B 49"), ascii("input_double_register_24")}), false),
      golden<SetupInputsReply>("setup inputs reply", cat({hex("00 0A 49 02"), ascii("DOUBLE")}),
                               false),
      golden<StartRequest>("start request", hex("00 03 53"), true),
      golden<StartReply>("start reply", hex("00 04 53 01"), true),
      golden<PauseRequest>("pause request", hex("00 03 50"), true),
      golden<PauseReply>("pause reply", hex("00 04 50 01"), true),
      golden<DataPackageView>("data package", hex("00 0C 55 02 C000000000000000"), false),
  };
}

// ---- golden bytes, encode direction ------------------------------------------------------------

TEST(GoldenBytes, ProtocolVersion) {
  EXPECT_EQ(encoded(ProtocolVersionRequest{2}), hex("00 05 56 00 02"));
  EXPECT_EQ(encoded(ProtocolVersionReply{true}), hex("00 04 56 01"));
  EXPECT_EQ(encoded(ProtocolVersionReply{false}), hex("00 04 56 00"));
  EXPECT_EQ(ProtocolVersionRequest::decode(hex("00 05 56 00 02")).version, 2);
  EXPECT_TRUE(ProtocolVersionReply::decode(hex("00 04 56 01")).accepted);
  EXPECT_FALSE(ProtocolVersionReply::decode(hex("00 04 56 00")).accepted);
}

TEST(GoldenBytes, UrcontrolVersion) {
  EXPECT_EQ(encoded(UrcontrolVersionRequest{}), hex("00 03 76"));
  EXPECT_EQ(encoded(UrcontrolVersionReply{5, 11, 4, 1234}),
            hex("00 13 76 00000005 0000000B 00000004 000004D2"));
  const auto v = UrcontrolVersionReply::decode(hex("00 13 76 00000005 0000000B 00000004 000004D2"));
  EXPECT_EQ(v.major, 5U);
  EXPECT_EQ(v.minor, 11U);
  EXPECT_EQ(v.bugfix, 4U);
  EXPECT_EQ(v.build, 1234U);
}

TEST(GoldenBytes, TextMessage) {
  const TextMessage msg{"hi", "RTDE", MessageLevel::kWarning};
  EXPECT_EQ(encoded(msg), hex("00 0C 4D 02 6869 04 52544445 02"));
  const TextMessage back = TextMessage::decode(hex("00 0C 4D 02 6869 04 52544445 02"));
  EXPECT_EQ(back.message, "hi");
  EXPECT_EQ(back.source, "RTDE");
  EXPECT_EQ(back.level, MessageLevel::kWarning);
  EXPECT_EQ(encoded(TextMessage{"", "", MessageLevel::kException}), hex("00 06 4D 00 00 00"));
}

TEST(GoldenBytes, MessageLevelNames) {
  EXPECT_EQ(level_name(MessageLevel::kException), "EXCEPTION");
  EXPECT_EQ(level_name(MessageLevel::kError), "ERROR");
  EXPECT_EQ(level_name(MessageLevel::kWarning), "WARNING");
  EXPECT_EQ(level_name(MessageLevel::kInfo), "INFO");
  EXPECT_EQ(level_name(static_cast<MessageLevel>(9)), "LEVEL_9");
}

TEST(GoldenBytes, SetupOutputs) {
  const Bytes request = cat({hex("00 1D 4F 407F400000000000"), ascii("timestamp,actual_q")});
  EXPECT_EQ(encoded(SetupOutputsRequest{500.0, {"timestamp", "actual_q"}}), request)
      << to_hex(encoded(SetupOutputsRequest{500.0, {"timestamp", "actual_q"}}));
  const auto req = SetupOutputsRequest::decode(request);
  EXPECT_EQ(req.frequency_hz, 500.0);
  EXPECT_EQ(req.names, (std::vector<std::string>{"timestamp", "actual_q"}));

  const Bytes reply = cat({hex("00 13 4F 01"), ascii("DOUBLE,VECTOR6D")});
  EXPECT_EQ(encoded(SetupOutputsReply{1, {FieldType::kDouble, FieldType::kVector6d}}), reply);
  const auto rep = SetupOutputsReply::decode(reply);
  EXPECT_EQ(rep.recipe_id, 1);
  EXPECT_EQ(rep.types, (std::vector<FieldType>{FieldType::kDouble, FieldType::kVector6d}));
}

TEST(GoldenBytes, SetupOutputsReplyWithNotFound) {
  const Bytes reply = cat({hex("00 1A 4F 01"), ascii("DOUBLE,NOT_FOUND,INT32")});
  EXPECT_EQ(
      encoded(SetupOutputsReply{1, {FieldType::kDouble, FieldType::kNotFound, FieldType::kInt32}}),
      reply);
  EXPECT_EQ(SetupOutputsReply::decode(reply).types[1], FieldType::kNotFound);
}

TEST(GoldenBytes, SetupInputs) {
  const Bytes request = cat({hex("00 1B 49"), ascii("input_double_register_24")});
  EXPECT_EQ(encoded(SetupInputsRequest{{"input_double_register_24"}}), request);
  EXPECT_EQ(SetupInputsRequest::decode(request).names,
            std::vector<std::string>{"input_double_register_24"});

  const Bytes reply = cat({hex("00 0A 49 02"), ascii("DOUBLE")});
  EXPECT_EQ(encoded(SetupInputsReply{2, {FieldType::kDouble}}), reply);
  const auto rep = SetupInputsReply::decode(reply);
  EXPECT_EQ(rep.recipe_id, 2);
  EXPECT_EQ(rep.types, std::vector<FieldType>{FieldType::kDouble});

  const Bytes in_use = cat({hex("00 10 49 00"), ascii("IN_USE,INT32")});
  EXPECT_EQ(encoded(SetupInputsReply{0, {FieldType::kInUse, FieldType::kInt32}}), in_use);
  EXPECT_EQ(SetupInputsReply::decode(in_use).types[0], FieldType::kInUse);
}

TEST(GoldenBytes, StartAndPause) {
  EXPECT_EQ(encoded(StartRequest{}), hex("00 03 53"));
  EXPECT_EQ(encoded(StartReply{true}), hex("00 04 53 01"));
  EXPECT_EQ(encoded(StartReply{false}), hex("00 04 53 00"));
  EXPECT_TRUE(StartReply::decode(hex("00 04 53 01")).accepted);
  EXPECT_FALSE(StartReply::decode(hex("00 04 53 00")).accepted);
  EXPECT_EQ(encoded(PauseRequest{}), hex("00 03 50"));
  EXPECT_EQ(encoded(PauseReply{true}), hex("00 04 50 01"));
  EXPECT_FALSE(PauseReply::decode(hex("00 04 50 00")).accepted);
  EXPECT_NO_THROW(StartRequest::decode(hex("00 03 53")));
  EXPECT_NO_THROW(PauseRequest::decode(hex("00 03 50")));
}

TEST(GoldenBytes, DataPackageEnvelope) {
  const Bytes fields = hex("C000000000000000");
  const Bytes package = hex("00 0C 55 02 C000000000000000");
  EXPECT_EQ(encoded(DataPackageView{2, fields}), package);
  const DataPackageView view = DataPackageView::decode(package);
  EXPECT_EQ(view.recipe_id, 2);
  EXPECT_EQ(view.fields.to_vector(), fields);
  EXPECT_EQ(view.fields.data(), package.data() + 4);  // a view, not a copy
}

TEST(GoldenBytes, EveryGoldenRoundTrips) {
  for (const Golden& g : all_goldens()) {
    EXPECT_EQ(g.roundtrip(g.bytes), g.bytes) << g.name;
  }
}

TEST(GoldenBytes, PackageTypeNames) {
  EXPECT_EQ(package_type_name(PackageType::kControlPackageSetupOutputs),
            "CONTROL_PACKAGE_SETUP_OUTPUTS");
  EXPECT_EQ(package_type_name(static_cast<PackageType>('x')), "UNKNOWN");
  int known = 0;
  for (unsigned code = 0; code < 256; ++code) {
    known += is_known_package_type(static_cast<std::uint8_t>(code)) ? 1 : 0;
  }
  EXPECT_EQ(known, 8);
  EXPECT_EQ(package_type(hex("00 03 53")), PackageType::kControlPackageStart);
  EXPECT_THROW(package_type(hex("00 03")), ProtocolError);
}

// ---- malformed input ---------------------------------------------------------------------------

// Every strict prefix, each in its own exactly-sized heap buffer so a read past the end would be
// caught by AddressSanitizer builds (and is reported as ProtocolError otherwise).
TEST(Malformed, EveryPrefixOfEveryPackageIsRejected) {
  for (const Golden& g : all_goldens()) {
    for (std::size_t len = 0; len < g.bytes.size(); ++len) {
      const Bytes prefix(g.bytes.begin(), g.bytes.begin() + static_cast<std::ptrdiff_t>(len));
      EXPECT_THROW(g.roundtrip(prefix), ProtocolError) << g.name << " prefix " << len;
    }
  }
}

// Shorter payload with the size field made consistent: reads must stop at the end of the package.
TEST(Malformed, ConsistentlySizedTruncationIsRejected) {
  for (const Golden& g : all_goldens()) {
    if (!g.fixed_layout) {
      continue;
    }
    for (std::size_t len = kHeaderSize; len < g.bytes.size(); ++len) {
      Bytes cut(g.bytes.begin(), g.bytes.begin() + static_cast<std::ptrdiff_t>(len));
      ByteWriter(cut).patch_u16(0, static_cast<std::uint16_t>(len));
      EXPECT_THROW(g.roundtrip(cut), ProtocolError) << g.name << " cut to " << len;
    }
  }
}

TEST(Malformed, TrailingBytesInFixedLayoutsAreRejected) {
  for (const Golden& g : all_goldens()) {
    if (!g.fixed_layout) {
      continue;
    }
    Bytes longer = g.bytes;
    longer.push_back(0);
    ByteWriter(longer).patch_u16(0, static_cast<std::uint16_t>(longer.size()));
    EXPECT_THROW(g.roundtrip(longer), ProtocolError) << g.name;
  }
}

TEST(Malformed, SizeFieldMustMatchThePackage) {
  for (const Golden& g : all_goldens()) {
    Bytes wrong = g.bytes;
    ByteWriter(wrong).patch_u16(0, static_cast<std::uint16_t>(wrong.size() + 1));
    EXPECT_THROW(g.roundtrip(wrong), ProtocolError) << g.name;
    Bytes longer = g.bytes;  // extra byte beyond the declared size
    longer.push_back(0);
    EXPECT_THROW(g.roundtrip(longer), ProtocolError) << g.name;
  }
}

TEST(Malformed, EachDecoderRejectsEveryOtherType) {
  const std::vector<Golden> goldens = all_goldens();
  for (const Golden& decoder : goldens) {
    for (const Golden& input : goldens) {
      if (input.bytes[2] == decoder.bytes[2]) {
        continue;  // same package type
      }
      EXPECT_THROW(decoder.roundtrip(input.bytes), ProtocolError)
          << decoder.name << " fed a " << input.name;
    }
  }
}

TEST(Malformed, SetupPayloadsTooShort) {
  EXPECT_THROW(SetupOutputsReply::decode(hex("00 03 4F")), ProtocolError);
  EXPECT_THROW(SetupInputsReply::decode(hex("00 03 49")), ProtocolError);
  EXPECT_THROW(SetupOutputsRequest::decode(hex("00 0A 4F 407F4000000000")), ProtocolError);
  EXPECT_THROW(DataPackageView::decode(hex("00 03 55")), ProtocolError);
}

TEST(Malformed, UnknownTypeStringInSetupReply) {
  EXPECT_THROW(SetupOutputsReply::decode(cat({hex("00 0A 4F 01"), ascii("STRING")})),
               ProtocolError);
  EXPECT_THROW(SetupInputsReply::decode(cat({hex("00 0A 49 01"), ascii("double")})), ProtocolError);
  EXPECT_THROW(SetupInputsReply::decode(cat({hex("00 0B 49 01"), ascii("DOUBLE,")})),
               ProtocolError);
}

TEST(Malformed, TextMessageLengthBeyondPackage) {
  EXPECT_THROW(TextMessage::decode(hex("00 0C 4D FF 6869 04 52544445 02")), ProtocolError);
  EXPECT_THROW(TextMessage::decode(hex("00 0C 4D 02 6869 09 52544445 02")), ProtocolError);
  EXPECT_THROW(TextMessage::decode(hex("00 0C 4D 02 6869 02 52544445 02")), ProtocolError);
}

TEST(Encode, TextMessageLimitsAreChecked) {
  Bytes out = hex("AA");
  const TextMessage long_message{std::string(256, 'x'), "src", MessageLevel::kInfo};
  const TextMessage long_source{"m", std::string(256, 'x'), MessageLevel::kInfo};
  const TextMessage longest{std::string(255, 'x'), "", MessageLevel::kInfo};
  EXPECT_THROW(long_message.encode(out), std::invalid_argument);
  EXPECT_THROW(long_source.encode(out), std::invalid_argument);
  EXPECT_EQ(out, hex("AA"));  // untouched
  EXPECT_NO_THROW(longest.encode(out));
  EXPECT_EQ(out.size(), 1U + 3U + 1U + 255U + 1U + 1U);
}

TEST(Encode, OversizedPackageIsRejectedAndLeavesBufferUnchanged) {
  SetupInputsRequest big;
  big.names.assign(7000, "register_x");  // 7000 * 11 bytes > 65535
  Bytes out = hex("AA BB");
  EXPECT_THROW(big.encode(out), ProtocolError);
  EXPECT_EQ(out, hex("AA BB"));
  SetupInputsRequest fits;  // exactly 65535 bytes: 3 header + 65532 characters
  fits.names.assign(1, std::string(65532, 'n'));
  out.clear();
  fits.encode(out);
  EXPECT_EQ(out.size(), 65535U);
  EXPECT_EQ(SetupInputsRequest::decode(out).names[0].size(), 65532U);
}

TEST(Encode, AppendsSoPackagesCanBeBatched) {
  Bytes out;
  StartRequest{}.encode(out);
  PauseRequest{}.encode(out);
  EXPECT_EQ(out, hex("00 03 53 00 03 50"));
}

}  // namespace
}  // namespace wabench::rtde
