#include "size_opt.h"  // first: the size options (size_opt.h)
#include "uart0.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <util/atomic.h>

#ifndef SERIAL_TX_BUFFER_SIZE
#define SERIAL_TX_BUFFER_SIZE 64
#endif
#define RX_SIZE 64  // as the Arduino core: 63 bytes waiting to be read
#define TX_SIZE SERIAL_TX_BUFFER_SIZE
#if (RX_SIZE & (RX_SIZE - 1)) || (TX_SIZE & (TX_SIZE - 1)) || TX_SIZE > 256
#error "uart0: buffer sizes must be powers of two <= 256"
#endif

Uart0 g_uart0;

// Bit 7 of a slot marks a gap (bytes were lost just before it), bits 0-6 hold the byte. The
// protocol is 7-bit ASCII: a received byte >= 0x80 is stored as 0x7F, which the parser treats
// alike (not printable: "E 1 ? unknown"). One ring, no second 64-byte array of marks.
static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail, rx_pending_gap;
static volatile uint32_t rx_lost;
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail;

ISR(USART_RX_vect) {
  const uint8_t st = UCSR0A;  // the error bits belong to the byte in UDR0: read them first
  const uint8_t b = UDR0;
  const uint8_t h = rx_head;
  const uint8_t next = (uint8_t)((h + 1) & (RX_SIZE - 1));
  const uint8_t dor = (st & _BV(DOR0)) ? 1 : 0;  // the UART lost a byte before this one
  const uint8_t drop = ((st & _BV(FE0)) || next == rx_tail) ? 1 : 0;  // garbled, or no room
  if (dor | drop) rx_lost += (uint8_t)(dor + drop);
  if (drop) {
    rx_pending_gap = 1;
    return;
  }
  rx_buf[h] = (uint8_t)(((b & 0x80) ? 0x7F : b) | ((rx_pending_gap | dor) ? 0x80 : 0));
  rx_pending_gap = 0;
  rx_head = next;
}

ISR(USART_UDRE_vect) {
  UDR0 = tx_buf[tx_tail];
  tx_tail = (uint8_t)((tx_tail + 1) & (TX_SIZE - 1));
  if (tx_head == tx_tail) UCSR0B &= (uint8_t)~_BV(UDRIE0);
}

void Uart0::begin(uint32_t baud) {
  // as the Arduino core: double speed, UBRR rounded (9600 baud at 16 MHz: UBRR 207, 0.2 % fast)
  const uint16_t ubrr = (uint16_t)((F_CPU / 4 / baud - 1) / 2);
  UCSR0A = _BV(U2X0);
  UBRR0H = (uint8_t)(ubrr >> 8);
  UBRR0L = (uint8_t)ubrr;
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);  // 8N1
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

int Uart0::available() { return (uint8_t)(rx_head - rx_tail) & (RX_SIZE - 1); }

int Uart0::read() {
  const uint8_t t = rx_tail;
  if (rx_head == t) return -1;
  const uint8_t b = rx_buf[t];
  gap_ = (uint8_t)(b >> 7);
  rx_tail = (uint8_t)((t + 1) & (RX_SIZE - 1));
  return b & 0x7F;
}

int Uart0::availableForWrite() { return (uint8_t)(tx_tail - tx_head - 1) & (TX_SIZE - 1); }

void Uart0::write(uint8_t b) {
  const uint8_t next = (uint8_t)((tx_head + 1) & (TX_SIZE - 1));
  while (next == tx_tail) {  // full: wait for the UDRE interrupt to make room
  }
  tx_buf[tx_head] = b;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    tx_head = next;
    UCSR0B |= _BV(UDRIE0);
  }
}

void Uart0::write(const uint8_t* p, uint8_t n) {
  while (n--) write(*p++);
}

void Uart0::println(char c) {
  write((uint8_t)c);
  write('\r');
  write('\n');
}

void Uart0::println(const __FlashStringHelper* s) {
  const char* p = (const char*)s;
  for (uint8_t c; (c = pgm_read_byte(p)) != 0; p++) write(c);
  write('\r');
  write('\n');
}

uint32_t Uart0::lost() {
  uint32_t n;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { n = rx_lost; }
  return n;
}

void Uart0::forget_gap() { rx_pending_gap = 0; }  // one byte: atomic
