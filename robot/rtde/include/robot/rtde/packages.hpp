#pragma once
// All typed RTDE messages of protocol version 2; each has encode() and a static decode() so the
// same code serves the client and a (virtual) controller.

#include "robot/rtde/packages/data_package.hpp"       // IWYU pragma: export
#include "robot/rtde/packages/header.hpp"             // IWYU pragma: export
#include "robot/rtde/packages/protocol_version.hpp"   // IWYU pragma: export
#include "robot/rtde/packages/setup_inputs.hpp"       // IWYU pragma: export
#include "robot/rtde/packages/setup_outputs.hpp"      // IWYU pragma: export
#include "robot/rtde/packages/start_pause.hpp"        // IWYU pragma: export
#include "robot/rtde/packages/text_message.hpp"       // IWYU pragma: export
#include "robot/rtde/packages/urcontrol_version.hpp"  // IWYU pragma: export
