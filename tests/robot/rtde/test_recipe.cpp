#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "robot/rtde/packages.hpp"
#include "robot/rtde/recipe.hpp"
#include "test_util.hpp"

namespace wabench::rtde {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::bits_of;
using test::from_bits;
using test::hex;
using test::to_hex;

// Bit-exact comparison (operator== on Value treats NaN != NaN and -0.0 == 0.0).
::testing::AssertionResult same_bits(const Value& a, const Value& b) {
  if (a.index() != b.index()) {
    return ::testing::AssertionFailure() << "different types";
  }
  Recipe one(0, {{"v", value_type(a)}});
  Bytes ea;
  Bytes eb;
  one.encode({a}, ea);
  one.encode({b}, eb);
  if (ea != eb) {
    return ::testing::AssertionFailure() << to_hex(ea) << " vs " << to_hex(eb);
  }
  return ::testing::AssertionSuccess();
}

Recipe all_types_recipe(std::uint8_t id) {
  std::vector<RecipeField> fields;
  for (std::size_t i = 0; i < kDataTypeCount; ++i) {
    const auto type = static_cast<FieldType>(i);
    fields.push_back({"f_" + std::string(type_name(type)), type});
  }
  return Recipe(id, fields);
}

TEST(Recipe, GoldenOutputDataPackage) {
  const Recipe recipe(1, {{"timestamp", FieldType::kDouble},
                          {"robot_mode", FieldType::kInt32},
                          {"runtime_state", FieldType::kUint32}});
  EXPECT_EQ(recipe.fields_size(), 16U);
  EXPECT_EQ(recipe.package_size(), 20U);
  const Bytes golden = hex("00 14 55 01 3FF8000000000000 00000007 00000002");
  Bytes out;
  recipe.encode({1.5, std::int32_t{7}, std::uint32_t{2}}, out);
  EXPECT_EQ(out, golden) << to_hex(out);
  std::vector<Value> values;
  recipe.decode(golden, values);
  ASSERT_EQ(values.size(), 3U);
  EXPECT_EQ(std::get<double>(values[0]), 1.5);
  EXPECT_EQ(std::get<std::int32_t>(values[1]), 7);
  EXPECT_EQ(std::get<std::uint32_t>(values[2]), 2U);
}

TEST(Recipe, GoldenInputDataPackageWithVectors) {
  const Recipe recipe(3, {{"a", FieldType::kBool},
                          {"b", FieldType::kUint8},
                          {"c", FieldType::kVector3d},
                          {"d", FieldType::kVector6Int32}});
  Bytes out;
  recipe.encode({true, std::uint8_t{0xFE}, std::array<double, 3>{1.0, -2.0, 0.5},
                 std::array<std::int32_t, 6>{-1, 0, 1, 2, 3, 0x7FFFFFFF}},
                out);
  const Bytes golden =
      hex("00 36 55 03 01 FE 3FF0000000000000 C000000000000000 3FE0000000000000"
          "FFFFFFFF 00000000 00000001 00000002 00000003 7FFFFFFF");
  EXPECT_EQ(out, golden) << to_hex(out);
}

TEST(Recipe, RoundTripsEveryTypeWithExtremeValues) {
  const Recipe recipe = all_types_recipe(7);
  const double nan_payload = from_bits(0x7FF8000000000123ULL);
  const double signaling_nan = from_bits(0x7FF0000000000001ULL);
  const double neg_nan = from_bits(0xFFFFFFFFFFFFFFFFULL);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kMax = std::numeric_limits<double>::max();
  constexpr double kDenorm = std::numeric_limits<double>::denorm_min();
  const std::vector<std::vector<Value>> cases = {
      {true, std::uint8_t{255}, std::numeric_limits<std::uint32_t>::max(),
       std::numeric_limits<std::uint64_t>::max(), std::numeric_limits<std::int32_t>::min(),
       nan_payload, std::array<double, 3>{signaling_nan, -0.0, kDenorm},
       std::array<double, 6>{kInf, -kInf, kMax, -kMax, neg_nan, 1e-300},
       std::array<std::int32_t, 6>{std::numeric_limits<std::int32_t>::min(),
                                   std::numeric_limits<std::int32_t>::max(), -1, 0, 1, -2},
       std::array<std::uint32_t, 6>{0, 1, 0x80000000U, 0xFFFFFFFFU, 0xDEADBEEFU, 42}},
      recipe.default_values(),
  };
  for (const std::vector<Value>& values : cases) {
    Bytes out;
    recipe.encode(values, out);
    ASSERT_EQ(out.size(), recipe.package_size());
    std::vector<Value> back;
    recipe.decode(out, back);
    ASSERT_EQ(back.size(), values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      EXPECT_TRUE(same_bits(values[i], back[i])) << recipe.fields()[i].name;
    }
    Bytes again;
    recipe.encode(back, again);
    EXPECT_EQ(again, out);
  }
  // The NaN payload really is on the wire, bit for bit.
  Bytes out;
  Recipe(0, {{"nan", FieldType::kDouble}}).encode({nan_payload}, out);
  EXPECT_EQ(out, hex("00 0C 55 00 7FF8000000000123"));
  std::vector<Value> back;
  Recipe(0, {{"nan", FieldType::kDouble}}).decode(out, back);
  EXPECT_EQ(bits_of(std::get<double>(back[0])), 0x7FF8000000000123ULL);
}

Value random_value(FieldType type, std::mt19937_64& rng) {
  const auto u64 = [&rng] { return rng(); };
  const auto u32 = [&rng] { return static_cast<std::uint32_t>(rng()); };
  const auto f64 = [&rng] { return from_bits(rng()); };  // any bit pattern, NaNs included
  switch (type) {
    case FieldType::kBool:
      return (rng() & 1U) != 0;
    case FieldType::kUint8:
      return static_cast<std::uint8_t>(rng());
    case FieldType::kUint32:
      return u32();
    case FieldType::kUint64:
      return u64();
    case FieldType::kInt32:
      return static_cast<std::int32_t>(u32());
    case FieldType::kDouble:
      return f64();
    case FieldType::kVector3d:
      return std::array<double, 3>{f64(), f64(), f64()};
    case FieldType::kVector6d:
      return std::array<double, 6>{f64(), f64(), f64(), f64(), f64(), f64()};
    case FieldType::kVector6Int32: {
      std::array<std::int32_t, 6> a{};
      for (auto& v : a) {
        v = static_cast<std::int32_t>(u32());
      }
      return a;
    }
    case FieldType::kVector6Uint32: {
      std::array<std::uint32_t, 6> a{};
      for (auto& v : a) {
        v = u32();
      }
      return a;
    }
    default:
      break;
  }
  throw std::logic_error("not a data type");
}

// Seeded property test: random recipes and random bit patterns survive encode -> decode -> encode.
TEST(Recipe, RandomRecipesRoundTripBitExact) {
  constexpr std::uint64_t kSeed = 20240601;
  constexpr int kCount = 300;
  std::mt19937_64 rng(kSeed);
  std::vector<Value> back;  // reused across iterations, like a control loop would
  for (int iteration = 0; iteration < kCount; ++iteration) {
    std::vector<RecipeField> fields(1 + rng() % 40);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      fields[i] = {"f" + std::to_string(i), static_cast<FieldType>(rng() % kDataTypeCount)};
    }
    const Recipe recipe(static_cast<std::uint8_t>(rng()), fields);
    std::vector<Value> values;
    values.reserve(fields.size());
    for (const RecipeField& f : fields) {
      values.push_back(random_value(f.type, rng));
    }
    Bytes out;
    recipe.encode(values, out);
    ASSERT_EQ(out.size(), recipe.package_size()) << "seed " << kSeed << " iteration " << iteration;
    recipe.decode(out, back);
    Bytes again;
    recipe.encode(back, again);
    ASSERT_EQ(again, out) << "seed " << kSeed << " iteration " << iteration;
  }
}

TEST(Recipe, EncodeChecksCountAndTypesAndLeavesBufferUnchanged) {
  const Recipe recipe(1, {{"timestamp", FieldType::kDouble}, {"mode", FieldType::kInt32}});
  Bytes out = hex("AA");
  EXPECT_THROW(recipe.encode({1.0}, out), std::invalid_argument);
  try {
    recipe.encode({1.0, std::uint32_t{7}}, out);  // UINT32 where INT32 is expected
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'mode'"), std::string::npos) << what;
    EXPECT_NE(what.find("INT32"), std::string::npos) << what;
    EXPECT_NE(what.find("UINT32"), std::string::npos) << what;
  }
  EXPECT_EQ(out, hex("AA"));
}

TEST(Recipe, DecodeRejectsWrongIdLengthAndType) {
  const Recipe recipe(1, {{"timestamp", FieldType::kDouble}});
  std::vector<Value> values;
  EXPECT_NO_THROW(recipe.decode(hex("00 0C 55 01 3FF0000000000000"), values));
  EXPECT_THROW(recipe.decode(hex("00 0C 55 02 3FF0000000000000"), values), ProtocolError);
  EXPECT_THROW(recipe.decode(hex("00 0B 55 01 3FF00000000000"), values), ProtocolError);
  EXPECT_THROW(recipe.decode(hex("00 0D 55 01 3FF0000000000000 00"), values), ProtocolError);
  EXPECT_THROW(recipe.decode(hex("00 0C 56 01 3FF0000000000000"), values), ProtocolError);
  EXPECT_THROW(recipe.decode(hex("00 04 55 01"), values), ProtocolError);
  EXPECT_THROW(recipe.decode(hex("00 03 55"), values), ProtocolError);
  EXPECT_THROW(recipe.decode(hex(""), values), ProtocolError);
  // Every prefix of a valid package, in exactly sized buffers.
  const Recipe all = all_types_recipe(4);
  Bytes full;
  all.encode(all.default_values(), full);
  for (std::size_t len = 0; len < full.size(); ++len) {
    const Bytes prefix(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(len));
    EXPECT_THROW(all.decode(prefix, values), ProtocolError) << len;
  }
}

TEST(Recipe, AccessorsAndDefaults) {
  const Recipe recipe(9, {{"timestamp", FieldType::kDouble}, {"actual_q", FieldType::kVector6d}});
  EXPECT_EQ(recipe.id(), 9);
  EXPECT_EQ(recipe.size(), 2U);
  EXPECT_EQ(recipe.index_of("actual_q"), 1U);
  EXPECT_FALSE(recipe.index_of("actual_qd"));
  EXPECT_EQ(recipe.names(), (std::vector<std::string>{"timestamp", "actual_q"}));
  const std::vector<Value> defaults = recipe.default_values();
  EXPECT_EQ(value_type(defaults[1]), FieldType::kVector6d);
  EXPECT_THROW(Recipe(1, {{"x", FieldType::kNotFound}}), std::invalid_argument);
  EXPECT_THROW(Recipe(1, {{"x", FieldType::kInUse}}), std::invalid_argument);
  EXPECT_EQ(Recipe().package_size(), 4U);
}

TEST(SetupCheck, NotFoundNamesTheFieldAndTheMeaning) {
  try {
    check_setup_reply(RecipeDirection::kOutputs, {"timestamp", "actual_qq", "ft_raw_wrench"},
                      {FieldType::kDouble, FieldType::kNotFound, FieldType::kNotFound});
    FAIL();
  } catch (const SetupError& e) {
    EXPECT_EQ(e.not_found(), (std::vector<std::string>{"actual_qq", "ft_raw_wrench"}));
    EXPECT_TRUE(e.in_use().empty());
    const std::string what = e.what();
    EXPECT_NE(what.find("'actual_qq'"), std::string::npos) << what;
    EXPECT_NE(what.find("'ft_raw_wrench'"), std::string::npos) << what;
    EXPECT_NE(what.find("NOT_FOUND"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown field"), std::string::npos) << what;
    EXPECT_NE(what.find("output"), std::string::npos) << what;
    EXPECT_EQ(what.find("'timestamp'"), std::string::npos) << what;
  }
}

TEST(SetupCheck, InUseNamesTheFieldAndTheOwner) {
  try {
    check_setup_reply(RecipeDirection::kInputs,
                      {"input_int_register_0", "input_double_register_24", "bogus"},
                      {FieldType::kInUse, FieldType::kDouble, FieldType::kNotFound});
    FAIL();
  } catch (const SetupError& e) {
    EXPECT_EQ(e.in_use(), std::vector<std::string>{"input_int_register_0"});
    EXPECT_EQ(e.not_found(), std::vector<std::string>{"bogus"});
    const std::string what = e.what();
    EXPECT_NE(what.find("IN_USE 'input_int_register_0'"), std::string::npos) << what;
    EXPECT_NE(what.find("another RTDE client or a fieldbus"), std::string::npos) << what;
    EXPECT_NE(what.find("NOT_FOUND 'bogus'"), std::string::npos) << what;
    EXPECT_NE(what.find("input"), std::string::npos) << what;
  }
}

TEST(SetupCheck, CountMismatchIsAProtocolError) {
  EXPECT_THROW(check_setup_reply(RecipeDirection::kOutputs, {"a", "b"}, {FieldType::kDouble}),
               ProtocolError);
  EXPECT_NO_THROW(check_setup_reply(RecipeDirection::kOutputs, {"a"}, {FieldType::kDouble}));
}

TEST(SetupCheck, FromSetupReplyBuildsTheRecipe) {
  const SetupOutputsReply reply =
      SetupOutputsReply::decode(test::cat({hex("00 13 4F 01"), test::ascii("DOUBLE,VECTOR6D")}));
  const Recipe recipe = Recipe::from_setup_reply(RecipeDirection::kOutputs, reply.recipe_id,
                                                 {"timestamp", "actual_q"}, reply.types);
  EXPECT_EQ(recipe.id(), 1);
  EXPECT_EQ(recipe.fields()[1].name, "actual_q");
  EXPECT_EQ(recipe.fields()[1].type, FieldType::kVector6d);
  EXPECT_EQ(recipe.fields_size(), 56U);
  EXPECT_THROW(
      Recipe::from_setup_reply(RecipeDirection::kOutputs, 1, {"x"}, {FieldType::kNotFound}),
      SetupError);
}

}  // namespace
}  // namespace wabench::rtde
