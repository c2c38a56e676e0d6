// Phase markers for cycle profiling: GPIOR0 (I/O 0x1E, data address 0x3E) on the AVR,
// nothing on the host. Values: config.h PHASE_*, documented in PROTOCOL.md.
#ifndef BASECOMP_PHASE_H
#define BASECOMP_PHASE_H

#ifdef __AVR__
#include <avr/io.h>
#define PHASE(p) (GPIOR0 = (p))
#else
#define PHASE(p) ((void)0)
#endif

#endif
