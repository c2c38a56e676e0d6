// Three hobby servos on pins 9, 10, 11 (PB1, PB2, PB3) from Timer1 (AVR only): CTC mode,
// prescaler 8 (0.5 us ticks), one pulse per servo per 20 ms frame, one after the other.
#ifndef BASECOMP_SERVO_TIMER1_H
#define BASECOMP_SERVO_TIMER1_H

#include <stdint.h>

// Start the frames with every servo at pulse_us.
void servo_begin(uint16_t pulse_us);
// New pulse widths (us, clamped to 544..2400), taken over together at the next frame start.
void servo_set(const uint16_t pulse_us[3]);

#endif
