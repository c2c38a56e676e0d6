/*
 * fastidle.h - skip the firmware's idle busy-wait without changing what it computes.
 *
 * Between two 50 Hz loop iterations the sketch polls micros() until it reaches g_next_tick_us
 * (GPIOR0 marker 0 = idle): main() calls loop(), which reads micros(), finds the tick not yet
 * reached and returns. Emulating that poll is most of the emulator's work. Each round of it
 * starts at loop()'s entry in the same CPU state (registers that matter, SP, SREG, memory; only
 * dead scratch values differ) and takes the same number of cycles, so the harness skips whole
 * rounds: at loop()'s entry, with the marker idle, interrupts enabled, none pending and
 * simavr's interrupt_state 0, it advances the cycle counter by k rounds (the round's length is
 * measured: two equal consecutive intervals between loop() entries with no interrupt and no
 * GPIOR0 write in between). k stops short of the next simavr cycle-timer event that can raise
 * an interrupt or drive a pin (every event but those of a timer with no interrupt enabled and
 * no compare output, which simavr catches up with their own times), of the lockstep run's end
 * and the next I/O poll (host bytes land at the same cycle), and of the cycle at which micros()
 * could reach the tick (8 µs and two rounds early). Everything then happens at the same cycle
 * as without the skip: tests/test_twin_speed.py checks the GPIOR0 marker log (every phase
 * change's cycle), the UART log (every byte's emulated time) and the servo log byte for byte.
 * idle_sleeps (stats) counts the jumps.
 *
 * Symbols (fastidle_init; the harness says on stderr why the skip is off, and the Python side
 * warns): the Arduino core's timer0_overflow_count and the sketch's g_next_tick_us, each
 * exactly one 4-byte SRAM object named NAME, or, for a C++ static, _ZL<len>NAME optionally
 * followed by LTO's ".lto_priv.<digits>" (firmware/basecomp/size_opt.h's options plus LTO
 * give _ZL14g_next_tick_us.lto_priv.N), and the one function "loop". No substring or suffix
 * matching beyond that.
 *
 * Fixed (was the "known regression" of the size options): with the symbol found again the
 * boot lines came out corrupted (a NUL byte, then setup() again). Cause: the skip then put the
 * core to sleep until the next interrupt, at any instruction of the idle path with I set, and
 * loop()'s early return (the idle path) now goes through a frame epilogue "OUT SPH; OUT SREG;
 * OUT SPL", which relies on the AVR running one more instruction after an OUT SREG that sets I.
 * The harness slept right after that OUT SREG; simavr counts the one-instruction latency down
 * while asleep, so the next timer-0 overflow ISR ran with SP half written (new SPH with the old
 * SPL: 6 B above the restored stack top) and pushed over loop()'s saved r28:r29; main()'s
 * "if (serialEventRun)" (r28:r29) then called address 0. The skip now acts only at loop()'s
 * entry with interrupt_state 0, and is cycle-exact (above) instead of sleeping (which moved the
 * loop's start by up to one round: F's t_us by up to 8 µs).
 */
#ifndef TWIN_FASTIDLE_H
#define TWIN_FASTIDLE_H

#include <stdint.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

/* look the symbols up (see "Symbols"); returns 1 if idle skipping is possible, else 0 and
 * fastidle_why says why */
int fastidle_init(avr_t *avr, elf_firmware_t *fw);
/* call after every instruction while the idle marker is set: at loop()'s entry, maybe advance
 * avr->cycle by whole idle-poll rounds, staying below `limit` (absolute cycle: the next I/O
 * poll or the end of a lockstep run). */
void fastidle_step(avr_t *avr, uint64_t limit);
extern uint64_t fastidle_sleeps, fastidle_skipped_cycles;
/* call on every GPIOR0 write */
void fastidle_marker(void);
/* why fastidle_init returned 0 (a sentence), "" otherwise */
extern char fastidle_why[256];

#endif
