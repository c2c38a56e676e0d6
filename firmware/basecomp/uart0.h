// uart0: the firmware's own USART0 driver, in place of Arduino's HardwareSerial (PROTOCOL.md
// "Framing and the drop counter"). The same interrupt-driven ring buffers as the core (63
// received bytes, SERIAL_TX_BUFFER_SIZE - 1 to send), but no received byte is dropped without
// notice: a byte that finds the receive ring full, and a byte the UART itself lost (data
// overrun DOR0, framing error FE0), is counted (lost()), and the place in the stream where it
// went missing is marked, so that the parser discards the line that lost it (read() then
// gap()). AVR only (not host-built); the sketch uses it under the name `Serial`.
#ifndef BASECOMP_UART0_H
#define BASECOMP_UART0_H

#include <stdint.h>

class __FlashStringHelper;

class Uart0 {
 public:
  void begin(uint32_t baud);
  int available();
  int read();  // the next received byte, -1 if none
  // 1 when bytes were lost just before the byte the last read() returned
  uint8_t gap() const { return gap_; }
  int availableForWrite();
  void write(uint8_t b);
  void write(const uint8_t* p, uint8_t n);
  void println(char c);
  void println(const __FlashStringHelper* s);
  uint32_t lost();  // received bytes dropped since boot
  // Forget a loss not yet attached to a byte (call after CMD_TIMEOUT_MS of silence: the line
  // that lost bytes has timed out by then, the next byte starts afresh)
  void forget_gap();

 private:
  uint8_t gap_;
};

extern Uart0 g_uart0;

#endif
