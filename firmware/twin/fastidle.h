/*
 * fastidle.h - skip the firmware's idle busy-wait without changing what it computes.
 *
 * Between two 50 Hz loop iterations the sketch polls micros() until it reaches g_next_tick_us
 * (GPIOR0 marker 0 = idle). Emulating that poll is most of the emulator's work. While the
 * marker is idle, interrupts are enabled and none is pending, the harness puts the emulated
 * core to sleep (simavr then jumps to its next cycle-timer event: a timer compare, an overflow,
 * a UART bit time) with a wake-up timer set a few microseconds before micros() reaches the
 * tick. Every interrupt still fires at its own cycle (they wake the core; their ISRs run as
 * before, then the core is put back to sleep); the loop then starts within one idle-poll
 * iteration (a few µs) of where it would have. Needs the ELF symbols timer0_overflow_count
 * (Arduino core) and g_next_tick_us (the sketch); without them it stays off.
 *
 * KNOWN REGRESSION (protocol 3's size options, firmware/basecomp/size_opt.h): LTO now renames
 * the sketch's static g_next_tick_us to _ZL14g_next_tick_us.lto_priv.N, so the skip is off and
 * every idle instruction is emulated (same results, slower). With the symbol found again the
 * boot lines come out corrupted (a NUL byte in the text): not understood yet, so it stays off
 * until it is (tests/test_twin_speed.py fails when it comes back on).
 */
#ifndef TWIN_FASTIDLE_H
#define TWIN_FASTIDLE_H

#include <stdint.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

/* look the symbols up; returns 1 if idle skipping is possible */
int fastidle_init(avr_t *avr, elf_firmware_t *fw);
/* call after an instruction while the idle marker is set: maybe sleep until at most
 * `limit` (absolute cycle: the next I/O poll or the end of a lockstep run). */
void fastidle_step(avr_t *avr, uint64_t limit);
extern uint64_t fastidle_sleeps, fastidle_skipped_cycles;

#endif
