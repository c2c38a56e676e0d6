// basecomp: the size options every translation unit of the sketch is compiled with, in the source
// so that the Arduino IDE (whose platform.txt passes only -Os -flto ...) builds the same code as
// `make`. Included first by every .cpp and by basecomp.ino.
//
// Why: with the HDT heading and the lever arm (PROTOCOL.md "Heading", "Lever arm") the sketch
// overflows the UNO's 32 256 B by about 1.1 KB with the IDE's flags. GCC's global common-
// subexpression elimination and loop-invariant motion trade flash for speed on the 8-bit core,
// mostly by keeping float temporaries alive in registers pairs that are then spilled; turning
// them off gives that back (measured with Debian's avr-gcc 5.4: `make -C firmware ide-size`).
// The onboard filter's cycle count is measured with them off (benchmarks/bench_orientation.py).
// Linker options (-mrelax) cannot be set from the source: `make` adds them, the IDE does not.
#ifndef BASECOMP_SIZE_OPT_H
#define BASECOMP_SIZE_OPT_H
// (issue 19) "no-tree-dominator-opts": 134 B, the room of the onboard filter's sea-mode step
// (qfilter.h QF_SEA_T_SETTLE); the stack's high-water mark moved by 4 B (tests/test_budget.py).
#pragma GCC optimize("no-gcse", "no-tree-loop-optimize", "no-ivopts", "no-move-loop-invariants", \
                     "no-split-wide-types", "no-tree-dominator-opts")
#endif
