// The virtual UR5e's field dictionary: UR's type strings for every field the runner uses,
// NOT_FOUND for anything else, the fieldbus range, and register writes with update counts.

#include <gtest/gtest.h>

#include "harness/virtual_robot/rtde_fields.hpp"
#include "robot/runner/register_map.hpp"

namespace wabench::harness {
namespace {

using rtde::FieldType;

TEST(RtdeFields, EveryRunnerOutputHasItsUrType) {
  for (const std::string& name : runner::output_recipe_names()) {
    EXPECT_TRUE(find_output_field(name).has_value()) << name;
  }
  const std::pair<const char*, FieldType> expected[] = {
      {"timestamp", FieldType::kDouble},
      {"actual_q", FieldType::kVector6d},
      {"actual_qd", FieldType::kVector6d},
      {"actual_TCP_pose", FieldType::kVector6d},
      {"actual_TCP_speed", FieldType::kVector6d},
      {"actual_TCP_force", FieldType::kVector6d},
      {"target_q", FieldType::kVector6d},
      {"ft_raw_wrench", FieldType::kVector6d},
      {"actual_tool_accelerometer", FieldType::kVector3d},
      {"robot_mode", FieldType::kInt32},
      {"joint_mode", FieldType::kVector6Int32},
      {"safety_mode", FieldType::kInt32},
      {"runtime_state", FieldType::kUint32},
      {"robot_status_bits", FieldType::kUint32},
      {"speed_scaling", FieldType::kDouble},
      {"actual_digital_input_bits", FieldType::kUint64},
      {"output_int_register_0", FieldType::kInt32},
      {"output_int_register_47", FieldType::kInt32},
      {"output_double_register_24", FieldType::kDouble},
      {"output_bit_registers0_to_31", FieldType::kUint32},
      {"output_bit_register_64", FieldType::kBool},
      {"input_int_register_24", FieldType::kInt32},  // inputs can be read back
      {"tool_output_mode", FieldType::kUint8},
  };
  for (const auto& [name, type] : expected) {
    const auto f = find_output_field(name);
    ASSERT_TRUE(f.has_value()) << name;
    EXPECT_EQ(f->type, type) << name;
  }
}

TEST(RtdeFields, UnknownOutputsAreNotFound) {
  for (const char* name :
       {"", "timestamps", "Timestamp", "output_int_register_48", "output_int_register_-1",
        "output_int_register_024", "output_int_register_", "output_bit_register_63",
        "output_bit_register_128", "actual_TCP_pose ", "input_int_register_x"}) {
    EXPECT_FALSE(find_output_field(name).has_value()) << '"' << name << '"';
  }
}

TEST(RtdeFields, EveryRunnerInputHasItsUrType) {
  for (const std::string& name : runner::input_recipe_names()) {
    const auto f = find_input_field(name);
    ASSERT_TRUE(f.has_value()) << name;
    EXPECT_EQ(f->type,
              name.find("_int_") != std::string::npos ? FieldType::kInt32 : FieldType::kDouble)
        << name;
    EXPECT_FALSE(is_fieldbus_input(*f)) << name << ": the runner must use registers 24-47";
  }
  EXPECT_EQ(find_input_field("input_bit_registers32_to_63")->type, FieldType::kUint32);
  EXPECT_EQ(find_input_field("input_bit_register_100")->type, FieldType::kBool);
  EXPECT_EQ(find_input_field("speed_slider_fraction")->type, FieldType::kDouble);
  EXPECT_FALSE(find_input_field("output_int_register_24").has_value());  // not writable
  EXPECT_FALSE(find_input_field("timestamp").has_value());
  EXPECT_FALSE(find_input_field("input_double_register_48").has_value());
}

TEST(RtdeFields, FieldbusOwnsRegistersBelow24) {
  EXPECT_TRUE(is_fieldbus_input(*find_input_field("input_int_register_0")));
  EXPECT_TRUE(is_fieldbus_input(*find_input_field("input_double_register_23")));
  EXPECT_TRUE(is_fieldbus_input(*find_input_field("input_bit_registers0_to_31")));
  EXPECT_FALSE(is_fieldbus_input(*find_input_field("input_int_register_24")));
  EXPECT_FALSE(is_fieldbus_input(*find_input_field("input_bit_register_64")));
  EXPECT_FALSE(is_fieldbus_input(*find_input_field("speed_slider_mask")));
}

TEST(RtdeFields, ApplyInputWritesAndCountsUpdates) {
  InputRegisters regs;
  const InputField counter = *find_input_field("input_int_register_24");
  EXPECT_TRUE(apply_input(counter, rtde::Value{std::int32_t{7}}, regs));
  EXPECT_TRUE(apply_input(counter, rtde::Value{std::int32_t{7}}, regs));
  EXPECT_EQ(regs.values.int_registers[24], 7);
  EXPECT_EQ(regs.int_updates[24], 2U);  // the same value twice is two updates
  EXPECT_FALSE(apply_input(counter, rtde::Value{1.5}, regs));  // wrong type: ignored
  EXPECT_EQ(regs.int_updates[24], 2U);

  const InputField vx = *find_input_field("input_double_register_24");
  EXPECT_TRUE(apply_input(vx, rtde::Value{0.25}, regs));
  EXPECT_EQ(regs.values.double_registers[24], 0.25);
  EXPECT_EQ(regs.double_updates[24], 1U);

  const InputField word = *find_input_field("input_bit_registers32_to_63");
  EXPECT_TRUE(apply_input(word, rtde::Value{std::uint32_t{0x80000001U}}, regs));
  EXPECT_TRUE(regs.values.bits[32]);
  EXPECT_FALSE(regs.values.bits[33]);
  EXPECT_TRUE(regs.values.bits[63]);
  EXPECT_EQ(pack_bit_word(regs.values.bits, 1), 0x80000001U);
  EXPECT_EQ(pack_bit_word(regs.values.bits, 0), 0U);
}

}  // namespace
}  // namespace wabench::harness
