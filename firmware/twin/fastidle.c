/* fastidle.c - see fastidle.h */
#include <ctype.h>
#include <stdio.h>
#include <string.h>
#include <simavr/sim_interrupts.h>
#include <simavr/sim_cycle_timers.h>
#include "fastidle.h"

#define TCNT0_ADDR 0x46
#define TIFR0_ADDR 0x35
#define SRAM_START 0x100	/* ATmega328P: internal SRAM 0x100-0x8FF (data space) */
#define SRAM_END 0x8FF
#define MARGIN_US 8		/* wake this long before micros() reaches the tick (2 ticks) */
#define MIN_SLEEP_CYCLES 256	/* not worth a sleep below this */

static uint16_t addr_ovf, addr_tick;	/* data-space addresses, 0 = unknown */
static uint64_t sleep_start;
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

int fastidle_init(avr_t *avr, elf_firmware_t *fw)
{
	(void)avr;
	fastidle_why[0] = 0;
	addr_tick = 0;
	addr_ovf = find(fw, "timer0_overflow_count");
	if (!addr_ovf) return 0;
	addr_tick = find(fw, "g_next_tick_us");
	return addr_tick != 0;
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

static avr_cycle_count_t wake(struct avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)when; (void)param;
	if (avr->state == cpu_Sleeping) avr->state = cpu_Running;
	return 0;
}

void fastidle_step(avr_t *avr, uint64_t limit)
{
	/* interrupt_state < 0: interrupts were just enabled (SEI, RETI, OUT SREG) and the next
	 * instruction must run before any interrupt, as on the chip. Asleep, simavr counts that
	 * latency down without running the instruction: after the OUT SREG of a function
	 * epilogue (OUT SPH; OUT SREG; OUT SPL) an ISR would push onto a half-written SP, over
	 * the frame's saved registers (fastidle.h, "Fixed"). */
	if (!addr_tick || avr->state != cpu_Running || !avr->sreg[S_I] ||
	    avr->interrupt_state < 0 || avr_has_pending_interrupts(avr))
		return;
	if (sleep_start) {		/* account the previous sleep */
		fastidle_skipped_cycles += avr->cycle - sleep_start;
		sleep_start = 0;
	}
	int32_t left_us = (int32_t)(rd32(avr, addr_tick) - micros_now(avr));
	if (left_us <= MARGIN_US) return;
	uint64_t until = avr->cycle + (uint64_t)(left_us - MARGIN_US) * (avr->frequency / 1000000u);
	if (until > limit) until = limit;
	if (until < avr->cycle + MIN_SLEEP_CYCLES) return;
	avr_cycle_timer_register(avr, until - avr->cycle, wake, NULL);
	avr->state = cpu_Sleeping;
	sleep_start = avr->cycle;
	fastidle_sleeps++;
}
