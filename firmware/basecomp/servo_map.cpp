#include "size_opt.h"  // first: the size options (size_opt.h)
#include "servo_map.h"

int8_t joint_clamp(int32_t val, uint8_t* clamped) {
  *clamped = 0;
  if (val < JOINT_MIN) {
    *clamped = 1;
    return JOINT_MIN;
  }
  if (val > JOINT_MAX) {
    *clamped = 1;
    return JOINT_MAX;
  }
  return (int8_t)val;
}

static int32_t arduino_map(int32_t x, int32_t in_min, int32_t in_max, int32_t out_min,
                           int32_t out_max) {
  return (x - in_min) * (out_max - out_min) / (in_max - in_min) + out_min;
}

int16_t servo_position(int8_t joint) {
  return (int16_t)arduino_map(joint, 90, -90, 0, 180);
}

uint16_t servo_pulse_us(int8_t joint) {
  int32_t pos = servo_position(joint);
  if (pos < 0) pos = 0;  // unreachable for a clamped joint; keeps the pulse in range anyway
  if (pos > 180) pos = 180;
  return (uint16_t)arduino_map(pos, 0, 180, SERVO_MIN_US, SERVO_MAX_US);
}

__attribute__((noinline)) void servo_lead(uint16_t pos[3], uint16_t us[3]) {
  const uint16_t h = SERVO_HALF_DEADBAND_US;
  for (uint8_t i = 0; i < 3; i++) {
    uint16_t x = us[i], p = pos[i];
    if (!p) p = x;
    if (x > p) {  // moving up: ahead by h; the servo drives to h below the pulse
      x += h;
      if (x > SERVO_MAX_US) x = SERVO_MAX_US;
      if (x > p + h) p = x - h;
    } else if (x < p) {  // moving down: likewise mirrored
      x -= h;
      if (x < SERVO_MIN_US) x = SERVO_MIN_US;
      if (x + h < p) p = x + h;
    }
    pos[i] = p;
    us[i] = x;
  }
}
