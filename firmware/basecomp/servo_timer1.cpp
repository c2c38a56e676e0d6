#include "size_opt.h"  // first: the size options (size_opt.h)
#include "servo_timer1.h"

#include <avr/interrupt.h>
#include <avr/io.h>

#include "servo_map.h"

#define FRAME_TICKS 40000u  // 20 ms at 0.5 us per tick
static volatile uint16_t s_pending[3];
static volatile uint8_t s_pending_new;
static uint16_t s_cur[3];
static uint8_t s_slot;

static uint16_t us_to_ticks(uint16_t us) {
  if (us < SERVO_MIN_US) us = SERVO_MIN_US;
  if (us > SERVO_MAX_US) us = SERVO_MAX_US;
  return (uint16_t)(us * 2u);
}

// Each compare match ends the current slot (timer restarts at 0 in CTC mode): the frame is
// [pulse 9][pulse 10][pulse 11][rest of 20 ms]. The pin edges come a constant ISR latency
// after the match, so the pulse widths are exact up to the jitter of other interrupts.
ISR(TIMER1_COMPA_vect) {
  switch (s_slot) {
    case 0:
      PORTB |= _BV(PB1);
      if (s_pending_new) {
        s_cur[0] = s_pending[0];
        s_cur[1] = s_pending[1];
        s_cur[2] = s_pending[2];
        s_pending_new = 0;
      }
      OCR1A = s_cur[0] - 1;
      s_slot = 1;
      break;
    case 1:
      PORTB = (uint8_t)((PORTB & ~_BV(PB1)) | _BV(PB2));
      OCR1A = s_cur[1] - 1;
      s_slot = 2;
      break;
    case 2:
      PORTB = (uint8_t)((PORTB & ~_BV(PB2)) | _BV(PB3));
      OCR1A = s_cur[2] - 1;
      s_slot = 3;
      break;
    default:
      PORTB &= (uint8_t)~_BV(PB3);
      OCR1A = FRAME_TICKS - s_cur[0] - s_cur[1] - s_cur[2] - 1;
      s_slot = 0;
      break;
  }
}

void servo_begin(uint16_t pulse_us) {
  const uint16_t t = us_to_ticks(pulse_us);
  s_cur[0] = s_cur[1] = s_cur[2] = t;
  s_pending_new = 0;
  PORTB &= (uint8_t) ~(_BV(PB1) | _BV(PB2) | _BV(PB3));
  DDRB |= _BV(PB1) | _BV(PB2) | _BV(PB3);
  const uint8_t sreg = SREG;
  cli();
  TCCR1A = 0;                       // OC1A/OC1B disconnected: pins driven by the ISR
  TCCR1B = _BV(WGM12) | _BV(CS11);  // CTC (TOP = OCR1A), clk/8
  TCNT1 = 0;
  s_slot = 0;
  OCR1A = 200;  // first frame starts 100 us from now
  TIFR1 = _BV(OCF1A);
  TIMSK1 = _BV(OCIE1A);
  SREG = sreg;
}

void servo_set(const uint16_t pulse_us[3]) {
  const uint16_t a = us_to_ticks(pulse_us[0]), b = us_to_ticks(pulse_us[1]),
                 c = us_to_ticks(pulse_us[2]);
  const uint8_t sreg = SREG;
  cli();
  s_pending[0] = a;
  s_pending[1] = b;
  s_pending[2] = c;
  s_pending_new = 1;
  SREG = sreg;
}
