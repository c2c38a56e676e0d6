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
 * iteration (a few µs) of where it would have: the loop's micros() readings (the t_us of R, F
 * and stream rows) may differ by up to two 4 µs steps, the filter's dt and so the last printed
 * digit of its angles with them, the servo edges by a few µs of ISR latency
 * (tests/test_twin_speed.py: 8 µs, 1e-6 rad and 3.8 µs seen on 3.5 s of sea state 5). Never while simavr's interrupt_state < 0 (see Fixed).
 *
 * Symbols (fastidle_init; the harness says on stderr why the skip is off, and the Python side
 * warns): the Arduino core's timer0_overflow_count and the sketch's g_next_tick_us, each
 * exactly one 4-byte SRAM object named NAME, or, for a C++ static, _ZL<len>NAME optionally
 * followed by LTO's ".lto_priv.<digits>" (firmware/basecomp/size_opt.h's options plus LTO
 * give _ZL14g_next_tick_us.lto_priv.N). No substring or suffix matching beyond that.
 *
 * Fixed (was the "known regression" of the size options): with the symbol found again the
 * boot lines came out corrupted (a NUL byte, then setup() again). Cause: loop()'s early
 * return (the idle path) now goes through a frame epilogue "OUT SPH; OUT SREG; OUT SPL",
 * which relies on the AVR running one more instruction after an OUT SREG that sets I. The
 * harness slept right after OUT SREG (I set, nothing pending); simavr counts the one-
 * instruction latency down while asleep, so the next timer-0 overflow ISR ran with SP half
 * written (new SPH with the old SPL: 6 B above the restored stack top) and pushed over
 * loop()'s saved r28:r29; main()'s "if (serialEventRun)" (r28:r29) then called address 0. fastidle_step
 * now never sleeps while interrupt_state < 0 (interrupts just enabled).
 */
#ifndef TWIN_FASTIDLE_H
#define TWIN_FASTIDLE_H

#include <stdint.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

/* look the symbols up (see "Symbols"); returns 1 if idle skipping is possible, else 0 and
 * fastidle_why says why */
int fastidle_init(avr_t *avr, elf_firmware_t *fw);
/* call after an instruction while the idle marker is set: maybe sleep until at most
 * `limit` (absolute cycle: the next I/O poll or the end of a lockstep run). */
void fastidle_step(avr_t *avr, uint64_t limit);
extern uint64_t fastidle_sleeps, fastidle_skipped_cycles;
/* call on every GPIOR0 write */
void fastidle_marker(void);
/* why fastidle_init returned 0 (a sentence), "" otherwise */
extern char fastidle_why[256];

#endif
