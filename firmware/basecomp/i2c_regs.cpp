// Small TWI master (ATmega328P datasheet, section 22 "2-wire Serial Interface"): each step
// writes TWCR and waits for the TWI interrupt, then checks the status code in TWSR.
//   write: START, SLA+W, reg, value, STOP
//   read:  START, SLA+W, reg, repeated START, SLA+R, n bytes (ACK all but the last), STOP
// A NACK ends the transaction with STOP. A step that does not finish within I2C_TIMEOUT_US
// (a stuck bus) resets the TWI (off, on again, clock kept) and sends no STOP.
// Why an interrupt and not a TWINT poll: simavr 1.6 (the emulated prototype, firmware/twin, and
// its JS mirror in web/) keeps TWINT as last written, so a polled TWINT reads "done" at once; its
// interrupt is raised when the step really ends. The ISR only records that and disables itself
// (TWIE off, TWINT left set: on the real TWI a 0 written to TWINT changes nothing).
#include "i2c_regs.h"

#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/io.h>

static const uint32_t I2C_TIMEOUT_US = 25000;  // Wire.setWireTimeout(25000, true) before

// TWSR status codes (master transmitter / receiver)
enum : uint8_t {
  TW_ST_START = 0x08, TW_ST_REP_START = 0x10, TW_ST_SLAW_ACK = 0x18, TW_ST_DATA_ACK = 0x28,
  TW_ST_SLAR_ACK = 0x40, TW_ST_RX_ACK = 0x50, TW_ST_RX_NACK = 0x58
};

static volatile uint8_t g_twi_done;

ISR(TWI_vect) {
  TWCR = _BV(TWEN);
  g_twi_done = 1;
}

static void twi_reset(void) {
  TWCR = 0;
  TWCR = _BV(TWEN);
}

// One bus step: clear TWINT with the extra control bits, wait; the status, or 0 on a timeout.
// TWEA is set on every step but the NACK of a read's last byte, as Wire did (same bus trace).
static uint8_t twi_step(uint8_t ctl) {
  g_twi_done = 0;
  TWCR = (uint8_t)(ctl | _BV(TWINT) | _BV(TWEN) | _BV(TWIE));
  const uint32_t t0 = micros();
  while (!g_twi_done) {
    if (micros() - t0 > I2C_TIMEOUT_US) {
      twi_reset();
      return 0;
    }
  }
  return (uint8_t)(TWSR & 0xF8);
}

// STOP, unless a timeout reset the TWI (then TWINT is clear and the bus is left alone).
static void twi_stop(void) {
  if (!(TWCR & _BV(TWINT))) return;
  TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWEA) | _BV(TWSTO);
  const uint32_t t0 = micros();
  while (TWCR & _BV(TWSTO)) {
    if (micros() - t0 > I2C_TIMEOUT_US) {
      twi_reset();
      return;
    }
  }
}

// (repeated) START then SLA+R/W; true when the slave ACKed its address. An ACKed SLA+W is
// accepted as 0x18 or 0x28 (as Wire did; simavr 1.6 reports 0x28, firmware/twin/README.md).
static bool twi_address(uint8_t sla) {
  uint8_t s = twi_step(_BV(TWSTA) | _BV(TWEA));
  if (s != TW_ST_START && s != TW_ST_REP_START) return false;
  TWDR = sla;
  s = twi_step(_BV(TWEA));
  if (sla & 1) return s == TW_ST_SLAR_ACK;
  return s == TW_ST_SLAW_ACK || s == TW_ST_DATA_ACK;
}

static bool twi_send(uint8_t b) {
  TWDR = b;
  return twi_step(_BV(TWEA)) == TW_ST_DATA_ACK;
}

void i2c_set_clock(uint32_t hz) {
  TWBR = (uint8_t)((F_CPU / hz - 16) / 2);
}

void i2c_begin(uint32_t hz) {
  PORTC |= _BV(PORTC4) | _BV(PORTC5);  // internal pull-ups on SDA (A4) and SCL (A5)
  TWSR = 0;                            // prescaler 1
  i2c_set_clock(hz);
  TWCR = _BV(TWEN);
}

bool i2c_write_reg(uint8_t addr, uint8_t reg, uint8_t value) {
  const bool ok = twi_address((uint8_t)(addr << 1)) && twi_send(reg) && twi_send(value);
  twi_stop();
  return ok;
}

bool i2c_read_regs(uint8_t addr, uint8_t reg, uint8_t* buf, uint8_t n) {
  bool ok = twi_address((uint8_t)(addr << 1)) && twi_send(reg) &&
            twi_address((uint8_t)((addr << 1) | 1));
  for (uint8_t i = 0; ok && i < n; ++i) {
    const bool last = (uint8_t)(i + 1) == n;
    ok = twi_step(last ? 0 : _BV(TWEA)) == (last ? TW_ST_RX_NACK : TW_ST_RX_ACK);
    buf[i] = TWDR;
  }
  twi_stop();
  return ok;
}
