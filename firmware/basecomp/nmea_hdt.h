// NMEA 0183 true heading from a ship's gyrocompass (protocol 3, PROTOCOL.md "Heading"):
// `$--HDT,<deg>,T*hh` on the command UART, any talker, checksum required (NMEA 0183: XOR of
// the bytes between '$' and '*', two hex digits). Host-checked against pynmea2
// (tests/test_heading.py).
#ifndef BASECOMP_NMEA_HDT_H
#define BASECOMP_NMEA_HDT_H

// A gyrocompass heading older than this (or none yet) sets HDT_STALE while the heading source
// is the gyrocompass (H1). Marine gyrocompasses send HDT at 1 Hz or faster (often 10 Hz):
// 1 s is a missed sentence or two, not a slow talker.
#define HDT_TIMEOUT_MS 1000UL

// The sentence itself is parsed by the command parser (protocol.cpp, its checksum and number
// code): '$' starts a line like a command letter; the reply to a valid HDT is none, to a bad
// one E 8 $ checksum (no or a wrong *hh), E 3 $ count (not "<deg>,T" after the address),
// E 2 $ number (the heading not a PROTOCOL.md number, e.g. empty), E 4 $ range (heading
// < 0 or >= 360). A valid sentence of another type ($HEROT...) is ignored without a reply.

#endif
