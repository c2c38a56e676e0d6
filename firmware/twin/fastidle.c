/* fastidle.c - see fastidle.h */
#include <stdio.h>
#include <string.h>
#include <simavr/sim_interrupts.h>
#include <simavr/sim_cycle_timers.h>
#include "fastidle.h"

#define TCNT0_ADDR 0x46
#define TIFR0_ADDR 0x35
#define MARGIN_US 8		/* wake this long before micros() reaches the tick (2 ticks) */
#define MIN_SLEEP_CYCLES 256	/* not worth a sleep below this */

static uint16_t addr_ovf, addr_tick;	/* data-space addresses, 0 = unknown */
static uint64_t sleep_start;
uint64_t fastidle_sleeps, fastidle_skipped_cycles;

static uint16_t find(elf_firmware_t *fw, const char *suffix)
{
	size_t ls = strlen(suffix);
	for (uint32_t i = 0; i < fw->symbolcount; i++) {
		const char *s = fw->symbol[i]->symbol;
		size_t l = strlen(s);
		if (l >= ls && !strcmp(s + l - ls, suffix) && (fw->symbol[i]->addr & 0xFF0000) == 0x800000)
			return (uint16_t)(fw->symbol[i]->addr & 0xFFFF);
	}
	return 0;
}

int fastidle_init(avr_t *avr, elf_firmware_t *fw)
{
	(void)avr;
	addr_ovf = find(fw, "timer0_overflow_count");
	addr_tick = find(fw, "g_next_tick_us");
	return addr_ovf && addr_tick;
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
	if (!addr_tick || avr->state != cpu_Running || !avr->sreg[S_I] ||
	    avr_has_pending_interrupts(avr))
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
