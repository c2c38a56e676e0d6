/*
 * i2c_trace.h - a log of every message on the emulated I2C (TWI) bus, for decoding the
 * firmware's own sensor traffic (thesis_lib.devices.i2c turns it into transactions; Figure 19).
 *
 * One line per simavr TWI message, in the order the bus saw them:
 *     t_s dir msg addr data
 * t_s   emulated time (s since the harness started, 7 decimals; 16 MHz cycles)
 * dir   M = from the master (the ATmega328P's TWI, simavr's TWI_IRQ_OUTPUT)
 *       S = from a slave to the master (TWI_IRQ_INPUT: address/data ACKs, read bytes)
 * msg   simavr's TWI_COND_* bit mask, hex (START 01, STOP 02, ADDR 04, ACK 08, WRITE 10,
 *       READ 20)
 * addr  the 8-bit address byte of the transfer (7-bit address << 1 | R/W), hex
 * data  the data byte (written byte, read byte, or the ACK bit), hex
 */
#ifndef TWIN_I2C_TRACE_H
#define TWIN_I2C_TRACE_H

#include <simavr/sim_avr.h>

/* Start logging the bus of `avr` to `path`. Call after every other TWI device is attached,
 * so that a master message is logged before the slaves' answers to it. 0 on success. */
int i2c_trace_open(avr_t *avr, const char *path);
void i2c_trace_flush(void);
void i2c_trace_close(void);

#endif
