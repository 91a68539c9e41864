#include "armtrack/live/board_link.hpp"

#include "armtrack/core/error.hpp"

namespace armtrack::live {

arm::ArmConfig SerialBoardLink::default_arm_config() const {
  throw UsageError("--arm-config arm.json is required with a real board (--port)");
}

}  // namespace armtrack::live
