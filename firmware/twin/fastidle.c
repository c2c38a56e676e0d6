/* fastidle.c - see fastidle.h */
#include <ctype.h>
#include <stdio.h>
#include <string.h>
#include <simavr/sim_interrupts.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
#include <simavr/avr_timer.h>
#include "fastidle.h"

#define TCNT0_ADDR 0x46
#define TIFR0_ADDR 0x35
#define SRAM_START 0x100	/* ATmega328P: internal SRAM 0x100-0x8FF (data space) */
#define SRAM_END 0x8FF
#define MARGIN_US 8		/* stop this long before micros() can reach the tick (2 of its steps) */
#define MIN_JUMP_CYCLES 256	/* not worth a jump below this */

static uint16_t addr_ovf, addr_tick;	/* data-space addresses, 0 = unknown */
uint64_t fastidle_sleeps, fastidle_skipped_cycles;
char fastidle_why[256];

/* `s` is `name`, or (C++ internal linkage) "_ZL<len><name>", optionally followed by LTO's
 * ".lto_priv.<digits>" (a static promoted across link-time partitions) */
static int name_matches(const char *s, const char *name)
{
	size_t n = strlen(name);
	char mangled[64];
	snprintf(mangled, sizeof mangled, "_ZL%zu%s", n, name);
	const char *rest;
	if (!strncmp(s, name, n)) rest = s + n;
	else if (!strncmp(s, mangled, strlen(mangled))) rest = s + strlen(mangled);
	else return 0;
	if (!*rest) return 1;
	if (strncmp(rest, ".lto_priv.", 10)) return 0;
	rest += 10;
	if (!*rest) return 0;
	for (; *rest; rest++)
		if (!isdigit((unsigned char)*rest)) return 0;
	return 1;
}

/* the data-space address of the one 4-byte SRAM object called `name` (name_matches), 0 if
 * there is none, several, or it has less than 4 bytes before the next symbol */
static uint16_t find(elf_firmware_t *fw, const char *name)
{
	int hits = 0;
	uint32_t addr = 0;
	for (uint32_t i = 0; i < fw->symbolcount; i++) {
		const char *s = fw->symbol[i]->symbol;
		uint32_t a = fw->symbol[i]->addr;
		if ((a & 0xFF0000) != 0x800000 || !name_matches(s, name)) continue;
		if (hits && (a & 0xFFFF) == addr) continue;	/* the same object twice */
		hits++;
		addr = a & 0xFFFF;
	}
	if (hits != 1) {
		snprintf(fastidle_why, sizeof fastidle_why, "%s symbol '%s' in the ELF",
			 hits ? "more than one" : "no SRAM", name);
		return 0;
	}
	if (addr < SRAM_START || addr + 3 > SRAM_END) {
		snprintf(fastidle_why, sizeof fastidle_why, "'%s' at 0x%04x is not in SRAM", name, addr);
		return 0;
	}
	for (uint32_t i = 0; i < fw->symbolcount; i++) {	/* room for a uint32_t */
		uint32_t a = fw->symbol[i]->addr;
		if ((a & 0xFF0000) == 0x800000 && (a & 0xFFFF) > addr && (a & 0xFFFF) < addr + 4) {
			snprintf(fastidle_why, sizeof fastidle_why,
				 "'%s' at 0x%04x is not a 4-byte object ('%s' at 0x%04x)", name, addr,
				 fw->symbol[i]->symbol, a & 0xFFFF);
			return 0;
		}
	}
	return (uint16_t)addr;
}

static uint32_t rd32(avr_t *avr, uint16_t a)
{
	return (uint32_t)avr->data[a] | (uint32_t)avr->data[a + 1] << 8 |
	       (uint32_t)avr->data[a + 2] << 16 | (uint32_t)avr->data[a + 3] << 24;
}

/* micros() as the Arduino core computes it: ((overflows << 8) + TCNT0) * 4 at 16 MHz */
static uint32_t micros_now(avr_t *avr)
{
	int io = TCNT0_ADDR - 32;
	uint8_t t = avr->io[io].r.c ? avr->io[io].r.c(avr, TCNT0_ADDR, avr->io[io].r.param)
				    : avr->data[TCNT0_ADDR];
	uint32_t m = rd32(avr, addr_ovf);
	if ((avr->data[TIFR0_ADDR] & 1) && t < 255) m++;
	return ((m << 8) + t) * 4u;
}

/* ------------------------------------------------------------------ the jump */
static uint16_t pc_loop;		/* byte address of loop()'s entry: the poll's head */
static avr_timer_t *timers[8];	/* the timer modules (quiet ones do not bound a jump) */
static int ntimers;
static uint64_t isr_seq, marker_seq;	/* ISR entries/returns, GPIOR0 writes */
static uint64_t last_cycle, last_isr, last_marker, cand, period;
static int have_last;

static void isr_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq; (void)value; (void)param;
	isr_seq++;
}

void fastidle_marker(void) { marker_seq++; }

/* a timer with no interrupt enabled and no compare output on a pin: its events (simavr
 * catches them up, with their own `when`, after a jump) change nothing the firmware reads
 * in its idle poll (only flags in TIFRn) */
static int quiet_timer(avr_t *avr, void *param)
{
	for (int i = 0; i < ntimers; i++) {
		avr_timer_t *t = timers[i];
		if ((void *)t != param) continue;
		if (avr_regbit_get(avr, t->overflow.enable)) return 0;
		for (int c = 0; c < AVR_TIMER_COMP_COUNT; c++)
			if (avr_regbit_get(avr, t->comp[c].interrupt.enable) ||
			    avr_regbit_get(avr, t->comp[c].com))
				return 0;
		return 1;
	}
	return 0;
}

/* the cycle of the next simavr event that may raise an interrupt or drive a pin: any cycle
 * timer but a quiet timer's (UART, enabled timers, the harness's own) */
static uint64_t next_event(avr_t *avr)
{
	for (avr_cycle_timer_slot_p t = avr->cycle_timers.timer; t; t = t->next)
		if (!quiet_timer(avr, t->param)) return t->when;
	return UINT64_MAX;
}

int fastidle_init(avr_t *avr, elf_firmware_t *fw)
{
	fastidle_why[0] = 0;
	addr_tick = pc_loop = 0;
	addr_ovf = find(fw, "timer0_overflow_count");
	if (!addr_ovf) return 0;
	addr_tick = find(fw, "g_next_tick_us");
	if (!addr_tick) return 0;
	int hits = 0;
	for (uint32_t i = 0; i < fw->symbolcount; i++)
		if (!strcmp(fw->symbol[i]->symbol, "loop") && fw->symbol[i]->addr < 0x800000) {
			pc_loop = (uint16_t)fw->symbol[i]->addr;
			hits++;
		}
	if (hits != 1 || !pc_loop) {
		snprintf(fastidle_why, sizeof fastidle_why, "%s function 'loop' in the ELF",
			 hits ? "more than one" : "no");
		addr_tick = pc_loop = 0;
		return 0;
	}
	ntimers = 0;
	for (avr_io_t *io = avr->io_port; io; io = io->next)
		if (io->kind && !strcmp(io->kind, "timer") && ntimers < 8)
			timers[ntimers++] = (avr_timer_t *)io;
	avr_irq_t *ints = avr_get_interrupt_irq(avr, AVR_INT_ANY);
	if (ints) avr_irq_register_notify(ints + AVR_INT_IRQ_RUNNING, isr_hook, NULL);
	else {
		snprintf(fastidle_why, sizeof fastidle_why, "simavr gives no interrupt-running IRQ");
		addr_tick = pc_loop = 0;
		return 0;
	}
	return 1;
}

void fastidle_step(avr_t *avr, uint64_t limit)
{
	if (!pc_loop || avr->pc != pc_loop) return;
	uint64_t c = avr->cycle;
	/* the poll's period: two equal consecutive loop() entries with the marker idle, no
	 * GPIOR0 write and no interrupt in between (every later clean interval must match) */
	if (have_last && isr_seq == last_isr && marker_seq == last_marker) {
		uint64_t d = c - last_cycle;
		if (period && d != period) period = 0;
		if (!period) {
			if (d == cand) period = d;
			cand = d;
		}
	}
	have_last = 1;
	last_cycle = c;
	last_isr = isr_seq;
	last_marker = marker_seq;
	/* interrupt_state != 0: interrupts just enabled (the next instruction must run first)
	 * or one pending; either way the chip would not simply go round the poll again */
	if (!period || avr->state != cpu_Running || !avr->sreg[S_I] || avr->interrupt_state ||
	    avr_has_pending_interrupts(avr))
		return;
	int32_t left_us = (int32_t)(rd32(avr, addr_tick) - micros_now(avr));
	if (left_us <= MARGIN_US) return;
	uint64_t bound = c + (uint64_t)(left_us - MARGIN_US) * (avr->frequency / 1000000u);
	bound = bound > c + 2 * period ? bound - 2 * period : c;	/* no skipped poll may see the tick */
	if (bound > limit) bound = limit;
	uint64_t e = next_event(avr);
	if (bound > e) bound = e;
	if (bound <= c + MIN_JUMP_CYCLES) return;
	uint64_t k = (bound - c - 1) / period;		/* c + k * period < bound */
	if (k < 2) return;
	avr->cycle += k * period;
	last_cycle = avr->cycle;
	fastidle_sleeps++;
	fastidle_skipped_cycles += k * period;
}
