#include <gtest/gtest.h>

#include "robot/rtde/error.hpp"
#include "robot/rtde/field_type.hpp"

namespace wabench::rtde {
namespace {

struct Expected {
  FieldType type;
  const char* name;
  std::size_t size;
};

// Independent copy of the RTDE guide's type table, so a typo in the library shows up here.
constexpr Expected kExpected[] = {
    {FieldType::kBool, "BOOL", 1},
    {FieldType::kUint8, "UINT8", 1},
    {FieldType::kUint32, "UINT32", 4},
    {FieldType::kUint64, "UINT64", 8},
    {FieldType::kInt32, "INT32", 4},
    {FieldType::kDouble, "DOUBLE", 8},
    {FieldType::kVector3d, "VECTOR3D", 24},
    {FieldType::kVector6d, "VECTOR6D", 48},
    {FieldType::kVector6Int32, "VECTOR6INT32", 24},
    {FieldType::kVector6Uint32, "VECTOR6UINT32", 24},
    {FieldType::kNotFound, "NOT_FOUND", 0},
    {FieldType::kInUse, "IN_USE", 0},
};

TEST(FieldType, NamesAndSizesMatchTheProtocol) {
  for (const Expected& e : kExpected) {
    EXPECT_EQ(type_name(e.type), e.name);
    EXPECT_EQ(wire_size(e.type), e.size) << e.name;
    EXPECT_EQ(parse_field_type(e.name), e.type) << e.name;
    EXPECT_EQ(is_data_type(e.type), e.size != 0) << e.name;
  }
}

TEST(FieldType, ValueAlternativesFollowTheEnum) {
  for (std::size_t i = 0; i < kDataTypeCount; ++i) {
    const auto type = static_cast<FieldType>(i);
    const Value v = default_value(type);
    EXPECT_EQ(value_type(v), type) << type_name(type);
  }
  EXPECT_EQ(value_type(Value{true}), FieldType::kBool);
  EXPECT_EQ(value_type(Value{std::uint8_t{1}}), FieldType::kUint8);
  EXPECT_EQ(value_type(Value{1.0}), FieldType::kDouble);
  EXPECT_EQ(value_type(Value{std::array<std::int32_t, 6>{}}), FieldType::kVector6Int32);
  EXPECT_THROW(default_value(FieldType::kNotFound), std::invalid_argument);
  EXPECT_THROW(default_value(FieldType::kInUse), std::invalid_argument);
}

TEST(FieldType, ParseIsExactAndCaseSensitive) {
  EXPECT_FALSE(parse_field_type("double"));
  EXPECT_FALSE(parse_field_type("DOUBLE "));
  EXPECT_FALSE(parse_field_type(""));
  EXPECT_FALSE(parse_field_type("STRING"));
}

TEST(FieldType, ParsesTypeLists) {
  EXPECT_EQ(parse_type_list("DOUBLE,VECTOR6D,NOT_FOUND,IN_USE"),
            (std::vector<FieldType>{FieldType::kDouble, FieldType::kVector6d, FieldType::kNotFound,
                                    FieldType::kInUse}));
  EXPECT_EQ(parse_type_list("INT32"), std::vector<FieldType>{FieldType::kInt32});
  EXPECT_TRUE(parse_type_list("").empty());
}

TEST(FieldType, RejectsBadTypeListsNamingTheEntry) {
  for (const char* bad : {"DOUBLE,,INT32", "DOUBLE,", ",DOUBLE", "DOUBLE,VECTOR7D", ","}) {
    EXPECT_THROW(parse_type_list(bad), ProtocolError) << bad;
  }
  try {
    parse_type_list("DOUBLE,VECTOR7D");
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("VECTOR7D"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("position 1"), std::string::npos) << e.what();
  }
}

TEST(FieldType, SplitAndJoinAreInverse) {
  const std::vector<std::string> names{"timestamp", "actual_q", "", "x"};
  EXPECT_EQ(join_list(names), "timestamp,actual_q,,x");
  EXPECT_EQ(split_list("timestamp,actual_q,,x"), names);
  EXPECT_TRUE(split_list("").empty());
  EXPECT_EQ(join_list({}), "");
  EXPECT_EQ(split_list(","), (std::vector<std::string>{"", ""}));
}

}  // namespace
}  // namespace wabench::rtde
