// The RTDE field table, register names, status codes and fields bound by name and type.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "robot/rtde/field_binding.hpp"
#include "robot/rtde/fields.hpp"
#include "robot/rtde/recipe.hpp"
#include "robot/rtde/ur_status.hpp"

namespace rtde = wabench::rtde;
using rtde::FieldType;

TEST(RtdeFieldTable, NamesAreUniqueAndTypesAreDataTypes) {
  for (const auto* table : {&rtde::fixed_output_specs(), &rtde::fixed_input_specs()}) {
    std::set<std::string> names;
    for (const rtde::FieldSpec& f : *table) {
      EXPECT_TRUE(names.insert(std::string(f.name)).second) << f.name;
      EXPECT_TRUE(rtde::is_data_type(f.type)) << f.name;
    }
  }
}

TEST(RtdeFieldTable, UnitsAndVersions) {
  const auto wrench = rtde::find_output_spec("ft_raw_wrench");
  ASSERT_TRUE(wrench.has_value());
  EXPECT_EQ(wrench->type, FieldType::kVector6d);
  EXPECT_EQ(wrench->unit, "N, N m");
  EXPECT_FALSE(rtde::available_in(*wrench, {5, 8}));
  EXPECT_TRUE(rtde::available_in(*wrench, {5, 9}));
  EXPECT_TRUE(rtde::available_in(*wrench, {6, 0}));
  EXPECT_FALSE(rtde::available_in(*wrench, {3, 15}));
  const auto timestamp = rtde::find_output_spec("timestamp");
  ASSERT_TRUE(timestamp.has_value());
  EXPECT_EQ(timestamp->unit, "s");
  EXPECT_TRUE(rtde::available_in(*timestamp, {5, 0}));
}

TEST(RtdeFieldTable, RegistersByPattern) {
  const auto r = rtde::parse_register_name("output_double_register_47");
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->input);
  EXPECT_EQ(r->kind, rtde::RegisterKind::kDouble);
  EXPECT_EQ(r->index, 47);
  EXPECT_EQ(rtde::find_output_spec("input_int_register_24")->type, FieldType::kInt32);
  EXPECT_EQ(rtde::find_input_spec("input_bit_register_64")->type, FieldType::kBool);
  EXPECT_EQ(rtde::find_output_spec("output_bit_registers32_to_63")->type, FieldType::kUint32);
  // Outputs cannot be written; numbers out of range or with leading zeros do not exist.
  EXPECT_FALSE(rtde::find_input_spec("output_int_register_24").has_value());
  for (const char* bad : {"input_int_register_48", "input_int_register_024",
                          "input_bit_register_63", "input_bit_register_128", "input_int_register_"})
    EXPECT_FALSE(rtde::parse_register_name(bad).has_value()) << bad;
  EXPECT_FALSE(rtde::find_output_spec("Timestamp").has_value());
}

TEST(UrStatus, CodesAndTheirNames) {
  EXPECT_EQ(rtde::code(rtde::SafetyMode::kProtectiveStop), 3);
  EXPECT_EQ(rtde::code(rtde::RuntimeState::kPlaying), 2u);
  EXPECT_EQ(rtde::code(rtde::RobotMode::kRunning), 7);
  EXPECT_EQ(rtde::describe_safety_mode(3), "safety_mode 3 (protective stop)");
  EXPECT_EQ(rtde::describe_safety_mode(13), "safety_mode 13 (system three position enabling stop)");
  EXPECT_EQ(rtde::describe_safety_mode(0), "safety_mode 0 (unknown)");
  EXPECT_EQ(rtde::describe_runtime_state(4), "runtime_state 4 (paused)");
  EXPECT_EQ(rtde::describe_robot_mode(-1), "robot_mode -1 (no controller)");
  EXPECT_EQ(rtde::describe_robot_mode(9), "robot_mode 9 (unknown)");
}

TEST(BoundField, BindsByNameAndTypeAndReadsThePosition) {
  const rtde::Recipe recipe(1, {{"timestamp", FieldType::kDouble},
                                {"robot_mode", FieldType::kInt32},
                                {"actual_q", FieldType::kVector6d}});
  const auto q = rtde::BoundField<std::array<double, 6>>::bind(recipe, "actual_q",
                                                               rtde::RecipeDirection::kOutputs);
  EXPECT_EQ(q.index(), 2u);
  std::vector<rtde::Value> values = recipe.default_values();
  q.set(values, {1, 2, 3, 4, 5, 6});
  EXPECT_EQ(q.get(values)[5], 6.0);
  static_assert(rtde::BoundField<std::uint32_t>::kType == FieldType::kUint32);
  static_assert(rtde::BoundField<std::array<double, 3>>::kType == FieldType::kVector3d);
}

TEST(BoundField, AMissingOrMistypedFieldNamesBoth) {
  const rtde::Recipe recipe(1, {{"robot_mode", FieldType::kUint32}});
  try {
    rtde::BoundField<std::int32_t>::bind(recipe, "robot_mode", rtde::RecipeDirection::kOutputs);
    ADD_FAILURE() << "bound a UINT32 field as INT32";
  } catch (const rtde::BindError& e) {
    EXPECT_STREQ(e.what(),
                 "output field robot_mode is UINT32 in the controller's setup reply; expected "
                 "INT32");
  }
  try {
    rtde::BoundField<double>::bind(recipe, "timestamp", rtde::RecipeDirection::kInputs);
    ADD_FAILURE() << "bound a missing field";
  } catch (const rtde::BindError& e) {
    EXPECT_STREQ(e.what(), "input recipe has no field timestamp");
  }
}
