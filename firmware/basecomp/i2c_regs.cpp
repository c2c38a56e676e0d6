#include "size_opt.h"  // first: the size options (size_opt.h)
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
static I2cCounters g_cnt;
static uint8_t g_timed_out;  // a step of the current transaction timed out

const I2cCounters* i2c_counters(void) { return &g_cnt; }

// A quarter of a 100 kHz SCL period, for the bit-banged bus clear.
static void half_bit(void) { delayMicroseconds(5); }

static uint8_t sda_high(void) { return (PINC & _BV(PINC4)) ? 1 : 0; }

// Open-drain lines by hand: "low" drives the pin to 0, "release" makes it an input with the
// pull-up (the GY-87's resistors pull it up too).
static void scl_low(void) { PORTC &= (uint8_t)~_BV(PORTC5); DDRC |= _BV(DDC5); }
static void scl_release(void) { DDRC &= (uint8_t)~_BV(DDC5); PORTC |= _BV(PORTC5); }
static void sda_low(void) { PORTC &= (uint8_t)~_BV(PORTC4); DDRC |= _BV(DDC4); }
static void sda_release(void) { DDRC &= (uint8_t)~_BV(DDC4); PORTC |= _BV(PORTC4); }

uint8_t i2c_bus_clear(void) {
  const uint8_t twcr = TWCR;
  TWCR = 0;  // TWI off: PC4/PC5 are plain port pins
  sda_release();
  scl_release();
  half_bit();
  if (sda_high()) {
    g_cnt.stuck = 0;
    TWCR = twcr & _BV(TWEN);
    return 1;
  }
  g_cnt.clears++;
  for (uint8_t i = 0; i < 9 && !sda_high(); i++) {  // a slave mid-byte: clock its bits out
    scl_low();
    half_bit();
    scl_release();
    half_bit();
  }
  const uint8_t freed = sda_high();
  if (freed) {  // STOP: SDA rises while SCL is high
    scl_low();
    sda_low();
    half_bit();
    scl_release();
    half_bit();
    sda_release();
    half_bit();
  }
  g_cnt.stuck = freed ? 0 : 1;
  TWCR = _BV(TWEN);
  return freed;
}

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
      g_timed_out = 1;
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
      g_timed_out = 1;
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
  i2c_bus_clear();                     // a slave left mid-byte by a reset holds SDA low
  TWSR = 0;                            // prescaler 1
  i2c_set_clock(hz);
  TWCR = _BV(TWEN);
}

// After a transaction: count a timeout or a NACK; a timeout, or a failure with SDA still low
// once the STOP is sent (a slave holding the bus), gets a bus clear.
static bool finish(bool ok) {
  if (g_timed_out) {
    g_cnt.timeouts++;
    g_timed_out = 0;
    i2c_bus_clear();
  } else if (!ok) {
    g_cnt.nacks++;
    if (!sda_high()) i2c_bus_clear();
  }
  if (ok) g_cnt.stuck = 0;  // a transaction went through: the bus is free
  return ok;
}

bool i2c_write_reg(uint8_t addr, uint8_t reg, uint8_t value) {
  const bool ok = twi_address((uint8_t)(addr << 1)) && twi_send(reg) && twi_send(value);
  twi_stop();
  return finish(ok);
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
  return finish(ok);
}
