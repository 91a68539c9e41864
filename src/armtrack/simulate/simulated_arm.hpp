// The arm.json of a simulated arm session: the simulator's description (sim/, which does not know
// the tracker) as the tracker's ArmConfig (arm/), which arm::arm_config_json writes. Header-only,
// so that the live emulation, the tests and the benchmarks use it without linking simulate/.
#pragma once

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/sim/arm_description.hpp"

namespace armtrack::simulate {

inline arm::ArmConfig arm_config_of(const sim::ArmDescription& d) {
  arm::ArmConfig c;
  c.rate_hz = d.rate_hz;
  arm::SegmentConfig* seg[2] = {&c.upper_arm, &c.forearm};
  arm::SensorConfig* sensor[2] = {&c.upper_arm_sensor, &c.forearm_sensor};
  for (int s = 0; s < 2; ++s) {
    const sim::ArmDescription::Segment& in = d.segments[s];
    seg[s]->length_m = in.length_m;
    seg[s]->mounting = in.mounting;
    seg[s]->sensor_position_m = in.sensor_position_m;
    seg[s]->has_sensor_position = true;
    sensor[s]->gyro_temp_coeff = in.gyro_temp_coeff;
    sensor[s]->acc_temp_coeff = in.acc_temp_coeff;
    sensor[s]->reference_temp_c = in.reference_temp_c;
  }
  c.hook_per_cable = d.hook_per_cable;
  if (d.table_top) {
    c.upper_arm_imu = false;
    c.start = "table-top";
    c.elbow_pivot_m = d.elbow_pivot_m;
  }
  if (d.torso) {
    c.torso_imu = true;
    c.torso.mounting = d.torso_segment.mounting;
    c.torso.sensor_position_m = d.torso_segment.sensor_position_m;
    c.torso.has_sensor_position = true;
    c.torso_sensor.gyro_temp_coeff = d.torso_segment.gyro_temp_coeff;
    c.torso_sensor.acc_temp_coeff = d.torso_segment.acc_temp_coeff;
    c.torso_sensor.reference_temp_c = d.torso_segment.reference_temp_c;
  }
  if (d.free_motion) {
    c.start = "free-motion";
    c.elbow = "flexion-pronation";
  }
  return c;
}

}  // namespace armtrack::simulate
