// machine.js - the prototype's electronics in JavaScript: the real firmware HEX on avr8js's
// ATmega328P core (16 MHz), the emulated GY-87 (gy87.js) on its I2C bus, its USART as a serial
// port, and its three servo pulse trains (PB1/PB2/PB3 = D9/D10/D11) decoded into joint angles.
//
// avr8js (MIT) provides the instruction set, the timers and the I/O ports. The interrupt
// controller, the USART and the TWI here are written to follow simavr 1.6's models, which the
// project's harness (firmware/twin) runs on, so that the same HEX behaves the same cycle for
// cycle on both (web/test/equivalence.test.mjs):
//   * an interrupt is taken 0 cycles after the instruction that raised it, not before two further
//     instructions after SEI/RETI/an SREG write set I, the highest-priority pending vector first;
//   * a UART byte takes 11 bit times (simavr counts a parity bit that 8N1 does not have);
//   * an I2C address or data byte takes 9 "TWI cycles" and simavr times one as 1 us (a 100 kHz
//     bus takes 10 us); the status after SLA+W reads 0x28 at once (the Wire library accepts it).
// timing: 'simavr' keeps these; timing: 'bus' times I2C and the UART as the real hardware
// (TWBR/prescaler bus clock, 10 bits per 8N1 character).
import { CPU, avrInstruction, AVRIOPort, portBConfig, portCConfig, portDConfig } from 'avr8js';
import { GY87, SRC_COUNTS } from './gy87.js';
import { GyrocompassRng, hdtSentence, checkGyrocompass } from './gyrocompass.js';
import { HW_SERVO_MIN_US, HW_SERVO_MAX_US, HW_SERVO_POSITION_RANGE_DEG, HW_SERVO_JOINT_LIMIT_DEG } from './hw_facts.js';
import { CAL_RECORD_ADDR, thesisCalibrationRecord } from './calibration.js';

export const F_CPU = 16e6;
export const SERVO_MIN_US = HW_SERVO_MIN_US; // the servo law's one definition: firmware/hardware.json
export const SERVO_MAX_US = HW_SERVO_MAX_US;
const GPIOR0 = 0x3e;
const POLL_CYCLES = 4096; // the harness's I/O poll (256 us): a deferred gyrocompass sentence waits one
const HOST_COMPLETE = 'RFIQPa \t'; // commands complete at their letter (the harness's host_in_line)
const SREG = 0x5f;

/** Parse Intel HEX text into a flash image (32 KiB). Errors name the line. */
export function parseHex(text, size = 0x8000) {
  const flash = new Uint8Array(size);
  let base = 0;
  const lines = text.split('\n');
  for (let i = 0; i < lines.length; i++) {
    const s = lines[i].trim();
    if (!s) continue;
    if (s[0] !== ':') throw new Error(`hex line ${i + 1}: does not start with ':'`);
    const bytes = [];
    for (let k = 1; k + 1 < s.length; k += 2) bytes.push(parseInt(s.substr(k, 2), 16));
    const n = bytes[0], addr = (bytes[1] << 8) | bytes[2], type = bytes[3];
    if (bytes.length !== n + 5 || bytes.some(Number.isNaN)) throw new Error(`hex line ${i + 1}: bad length or digit`);
    if ((bytes.reduce((a, b) => a + b, 0) & 0xff) !== 0) throw new Error(`hex line ${i + 1}: bad checksum`);
    if (type === 0) {
      for (let k = 0; k < n; k++) {
        const a = base + addr + k;
        if (a >= size) throw new Error(`hex line ${i + 1}: address 0x${a.toString(16)} beyond flash`);
        flash[a] = bytes[4 + k];
      }
    } else if (type === 1) break;
    else if (type === 2) base = ((bytes[4] << 8) | bytes[5]) << 4;
    else if (type === 4) base = ((bytes[4] << 8) | bytes[5]) << 16;
  }
  return flash;
}

// ------------------------------------------------------------------ interrupts (simavr 1.6)
class Interrupts {
  constructor(cpu) {
    this.cpu = cpu;
    this.fifo = [];
    this.state = 0; // simavr's interrupt_state: <0 delay after I set, 0 nothing, >0 service
    this.entryCycles = 0;
    // avr8js peripherals call these on the CPU: route them here
    cpu.setInterruptFlag = (v) => this.raise(v);
    cpu.clearInterrupt = (v, clearFlag = true) => this.clear(v, clearFlag);
    cpu.clearInterruptByFlag = (v, value) => { if (value & v.flagMask) this.clear(v, true); };
    cpu.updateInterruptEnable = (v, value) => {
      // simavr does not pend an already-raised flag when its enable bit is set; a vector
      // disabled while pending is dropped when it comes up for service.
      void v; void value;
    };
    cpu.queueInterrupt = () => {};
  }

  iflag() { return (this.cpu.data[SREG] & 0x80) !== 0; }

  raise(v) {
    if (v.pending) return;
    const { data } = this.cpu;
    if (v.flagRegister >= 0) data[v.flagRegister] |= v.flagMask;
    if (data[v.enableRegister] & v.enableMask) {
      v.pending = true;
      this.fifo.push(v);
      if (this.iflag() && this.state === 0) this.state = 1;
    }
  }

  clear(v, clearFlag = true) {
    v.pending = false;
    if (clearFlag && !v.sticky && v.flagRegister >= 0) this.cpu.data[v.flagRegister] &= ~v.flagMask;
  }

  /** After each instruction: follow I-flag changes, then service (avr_service_interrupts). */
  service(iBefore) {
    const iNow = this.iflag();
    if (iNow && !iBefore) this.state = -2;
    else if (!iNow && iBefore) this.state = 0;
    return iNow;
  }

  serviceNow() {
    if (!this.iflag() || !this.state) return;
    if (this.state < 0) {
      this.state++;
      if (this.state === 0) this.state = this.fifo.length ? 1 : 0;
      return;
    }
    let mini = 0;
    for (let i = 1; i < this.fifo.length; i++) if (this.fifo[i].address < this.fifo[mini].address) mini = i;
    const v = this.fifo[mini];
    this.fifo.splice(mini, 1);
    if (!v) { this.state = 0; return; }
    const { cpu } = this;
    if (!(cpu.data[v.enableRegister] & v.enableMask) || !v.pending) {
      v.pending = false;
      this.state = this.fifo.length ? 1 : 0;
      return;
    }
    const sp = cpu.dataView.getUint16(93, true);
    cpu.data[sp] = cpu.pc & 0xff;
    cpu.data[sp - 1] = (cpu.pc >> 8) & 0xff;
    cpu.dataView.setUint16(93, sp - 2, true);
    cpu.data[SREG] &= 0x7f;
    this.state = 0;
    cpu.cycles += this.entryCycles;
    cpu.pc = v.address;
    this.clear(v, true);
  }
}

// ------------------------------------------------------------------ USART0 (simavr 1.6)
const UCSR0A = 0xc0, UCSR0B = 0xc1, UCSR0C = 0xc2, UBRR0L = 0xc4, UBRR0H = 0xc5, UDR0 = 0xc6;

class Usart {
  constructor(m, bitsExtra) {
    this.m = m;
    const { cpu } = m;
    this.cpu = cpu;
    this.bitsExtra = bitsExtra; // simavr: 1 (a parity bit counted always)
    this.rxc = { address: 0x24, flagRegister: UCSR0A, flagMask: 0x80, enableRegister: UCSR0B, enableMask: 0x80, sticky: true };
    this.udre = { address: 0x26, flagRegister: UCSR0A, flagMask: 0x20, enableRegister: UCSR0B, enableMask: 0x20, sticky: true };
    this.txc = { address: 0x28, flagRegister: UCSR0A, flagMask: 0x40, enableRegister: UCSR0B, enableMask: 0x40 };
    this.input = [];
    this.txCnt = 0;
    this.rxCnt = 0;
    this.rxcRaiseTime = 0;
    this.txPump = null;
    this.rxPump = null;
    this.onByte = null;
    // reset: UDRE set, TXEN set (simavr's "printf without enabling"), 100 us per byte
    cpu.data[UCSR0A] |= 0x20;
    cpu.data[UCSR0C] |= 0x06;
    cpu.data[UCSR0B] |= 0x08;
    this.cyclesPerByte = 100 * 16;
    cpu.writeHooks[UBRR0L] = cpu.writeHooks[UBRR0H] = (v, old, addr) => { cpu.data[addr] = v; this.baud(); return true; };
    cpu.writeHooks[UCSR0C] = (v) => { cpu.data[UCSR0C] = v; return true; };
    cpu.writeHooks[UCSR0A] = (v) => this.writeCtl(UCSR0A, v);
    cpu.writeHooks[UCSR0B] = (v) => this.writeCtl(UCSR0B, v);
    cpu.writeHooks[UDR0] = (v) => { this.writeUdr(v); return true; };
    cpu.readHooks[UDR0] = () => this.readUdr();
  }

  // simavr's avr_uart_clear_interrupt: clears a raised flag even of a sticky vector
  uclear(v) {
    const d = this.cpu.data;
    if (d[v.flagRegister] & v.flagMask) {
      v.pending = false;
      d[v.flagRegister] &= ~v.flagMask;
    }
  }

  get rxen() { return (this.cpu.data[UCSR0B] & 0x10) !== 0; }

  get txen() { return (this.cpu.data[UCSR0B] & 0x08) !== 0; }

  baud() {
    const d = this.cpu.data;
    const val = d[UBRR0L] | (d[UBRR0H] << 8);
    const ucsz = ((d[UCSR0C] >> 1) & 3) | (d[UCSR0B] & 0x04);
    const db = [5, 6, 7, 8, 8, 8, 8, 9][ucsz];
    const sb = 1 + ((d[UCSR0C] >> 3) & 1);
    const word = 1 + db + this.bitsExtra + sb;
    let cpb = (val + 1) * 8;
    if (!(d[UCSR0A] & 0x02)) cpb *= 2;
    this.cyclesPerByte = cpb * word;
  }

  timer(fn, cycles) {
    // a simavr cycle timer: due at (instruction start + cycles), processed after an instruction
    return this.m.at(this.m.now() + cycles, fn);
  }

  writeCtl(addr, v) {
    const { cpu, m } = this;
    const d = cpu.data;
    let masked = v;
    let clearTxc = false;
    if (addr === UCSR0A) {
      masked = (masked & ~0x20) | (d[UCSR0A] & 0x20);
      masked = (masked & ~0x40) | (d[UCSR0A] & 0x40);
      if (v & 0x40) clearTxc = true;
      masked = (masked & ~0x80) | (d[UCSR0A] & 0x80);
      masked = (masked & ~0x10) | (d[UCSR0A] & 0x10);
      masked &= ~0x08;
      masked = (masked & ~0x04) | (d[UCSR0A] & 0x04);
    }
    const txen = this.txen, rxen = this.rxen, udrie = (d[UCSR0B] & 0x20) !== 0;
    d[addr] = masked;
    const ntxen = this.txen, nrxen = this.rxen, nudrie = (d[UCSR0B] & 0x20) !== 0;
    if (!udrie && nudrie && ntxen && !this.txPump) m.irq.raise(this.udre);
    if (clearTxc) this.uclear(this.txc);
    if (nrxen !== rxen && !nrxen) {
      m.cancel(this.rxPump); this.rxPump = null;
      this.input.length = 0;
      this.uclear(this.rxc);
    }
    if (ntxen !== txen && !ntxen) this.uclear(this.udre);
    if (addr === UCSR0A || addr === UCSR0B) this.baud();
    return true;
  }

  txPumpFn = (when) => {
    const { m } = this;
    if (this.txCnt) {
      if (this.txCnt === 1) m.irq.raise(this.txc);
      this.txCnt--;
    }
    if (this.txCnt) {
      if (this.cpu.data[UCSR0A] & 0x20) this.uclear(this.udre);
      return when + this.cyclesPerByte;
    }
    if (this.txen) {
      m.irq.raise(this.udre);
      if (!(this.cpu.data[UCSR0B] & 0x20)) return 0;
      return when + this.cyclesPerByte;
    }
    return 0;
  };

  writeUdr(v) {
    const { m } = this;
    if (this.cpu.data[UCSR0A] & 0x20) this.uclear(this.udre);
    if (this.txen) {
      if (this.onByte) this.onByte(v, m.now());
      this.txCnt++;
      if (!this.txPump) this.txPump = m.periodic(m.now() + this.cyclesPerByte, this.txPumpFn, () => { this.txPump = null; });
    }
  }

  rxPumpFn = (when) => {
    if (this.rxen && this.input.length) {
      if (!(this.cpu.data[UCSR0A] & 0x80)) {
        this.rxcRaiseTime = when;
        this.rxCnt = 0;
      }
      this.m.irq.raise(this.rxc);
      return when + this.cyclesPerByte;
    }
    return 0;
  };

  /** A byte from the host (simavr's UART_IRQ_INPUT). Returns false if the receiver is off. */
  input1(v) {
    const { m } = this;
    if (!this.rxen) return false;
    if (!this.input.length && !this.rxPump) {
      this.rxPump = m.periodic(m.now() + this.cyclesPerByte, this.rxPumpFn, () => { this.rxPump = null; });
      this.rxCnt = 0;
    }
    if (this.input.length >= 64) return false; // overrun: the byte is lost
    this.input.push(v);
    return true;
  }

  readUdr() {
    const { cpu, m } = this;
    let v = 0;
    if (!this.rxen || !(cpu.data[UCSR0A] & 0x80)) {
      v = 0;
    } else if (this.input.length) {
      v = this.input.shift();
      this.rxCnt++;
      if (this.rxCnt > 1 && (m.now() - this.rxcRaiseTime) / this.rxCnt < this.cyclesPerByte) {
        this.uclear(this.rxc);
        this.rxCnt = 0;
      }
    }
    if (!this.input.length) {
      m.cancel(this.rxPump); this.rxPump = null;
      this.uclear(this.rxc);
    }
    cpu.data[UDR0] = v;
    return v;
  }
}


// ------------------------------------------------------------------ EEPROM (simavr 1.6)
// A write completes at once (EEPE reads 0 again right away), the EE_READY interrupt follows
// 3.4 ms later; EEMPE clears itself 4 cycles after it is set. The contents survive a reset.
const EECR = 0x3f, EEDR = 0x40, EEARL = 0x41, EEARH = 0x42;

class Eeprom {
  constructor(m, mem) {
    this.m = m;
    this.mem = mem;
    const { cpu } = m;
    this.cpu = cpu;
    this.ready = { address: 0x2c, flagRegister: -1, flagMask: 0, enableRegister: EECR, enableMask: 0x08 };
    this.mpeEv = null;
    this.readyEv = null;
    cpu.writeHooks[EECR] = (v) => { this.write(v); return true; };
  }

  write(v) {
    const d = this.cpu.data, m = this.m;
    const eempe = d[EECR] & 0x04;
    d[EECR] = v;
    if (!eempe && (d[EECR] & 0x04)) {
      m.cancel(this.mpeEv);
      this.mpeEv = m.at(m.now() + 4, () => { this.mpeEv = null; d[EECR] &= ~0x04; });
    }
    const addr = (d[EEARL] | (d[EEARH] << 8)) & (this.mem.length - 1);
    if (eempe && (d[EECR] & 0x02)) {
      this.mem[addr] = d[EEDR];
      d[EECR] &= ~0x04;
      m.cancel(this.readyEv);
      this.readyEv = m.at(m.now() + 3400 * 16, () => { this.readyEv = null; m.irq.raise(this.ready); });
    }
    if (d[EECR] & 0x01) d[EEDR] = this.mem[addr];
    d[EECR] &= ~0x03;
  }
}

// ------------------------------------------------------------------ TWI (simavr 1.6 master)
const TWBR = 0xb8, TWSR = 0xb9, TWDR = 0xbb, TWCR = 0xbc;
const C_START = 0x01, C_ADDR = 0x04, C_ACK = 0x08, C_WRITE = 0x10, C_READ = 0x20;

class Twi {
  constructor(m, device, timing) {
    this.m = m;
    const { cpu } = m;
    this.cpu = cpu;
    this.dev = device;
    this.timing = timing;
    this.vec = { address: 0x30, flagRegister: TWCR, flagMask: 0x80, enableRegister: TWCR, enableMask: 0x01, sticky: true };
    this.state = 0;
    this.peer = 0;
    this.next = 0;
    this.pending = null;
    cpu.data[TWSR] = 0xf8;
    cpu.writeHooks[TWCR] = (v) => { this.writeCr(v); return true; };
    cpu.writeHooks[TWDR] = (v) => { cpu.data[TWDR] = v; this.state |= C_WRITE; return true; };
    cpu.readHooks[TWDR] = () => { this.state |= C_READ; return cpu.data[TWDR]; };
    cpu.writeHooks[TWSR] = (v) => { cpu.data[TWSR] = (v & 0x07) | (cpu.data[TWSR] & 0xf8); return true; };
  }

  status(v, interrupt) {
    const d = this.cpu.data;
    d[TWSR] = (d[TWSR] & 0x07) | (v & 0xf8);
    if (interrupt) this.m.irq.raise(this.vec);
  }

  delay(twiCycles, state) {
    this.next = state;
    let per;
    if (this.timing === 'simavr') per = 16; // simavr 1.6: one TWI cycle = 1 us
    else {
      const d = this.cpu.data;
      per = 16 + 2 * d[TWBR] * (4 ** (d[TWSR] & 3)); // SCL period in CPU cycles
    }
    this.m.cancel(this.pending);
    this.pending = this.m.at(this.m.now() + twiCycles * per, () => {
      this.pending = null;
      this.status(this.next, true);
      this.next = 0;
    });
  }

  writeCr(v) {
    const { cpu } = this;
    const d = cpu.data;
    const twen = (d[TWCR] & 0x04) !== 0, twsta = (d[TWCR] & 0x20) !== 0, twsto = (d[TWCR] & 0x10) !== 0;
    const twint = d[TWCR] & 0x80;
    d[TWCR] = v;
    if (twen !== ((d[TWCR] & 0x04) !== 0)) {
      if (twen) { // switched off
        d[TWCR] &= ~(0x40 | 0x20 | 0x10);
        this.m.irq.clear(this.vec);
        d[TWDR] = 0xff;
        this.status(0xf8, false);
        this.state = 0;
        this.peer = 0;
      }
    }
    if (!(d[TWCR] & 0x04)) return;
    const cleared = (d[TWCR] & 0x80) !== 0;
    if (cleared) this.m.irq.clear(this.vec); // sticky: TWINT stays as written
    else d[TWCR] = (d[TWCR] & 0x7f) | twint;
    if (!twsto && (d[TWCR] & 0x10)) {
      if (this.state & C_START) this.dev.stop();
      d[TWCR] &= ~0x10;
      this.status(0xf8, false);
      this.state = 0;
    }
    if (!twsta && (d[TWCR] & 0x20)) {
      this.delay(0, this.state & C_START ? 0x10 : 0x08);
      this.peer = 0;
      this.state = C_START;
    }
    const data = cleared && !(d[TWCR] & 0x20) && !(d[TWCR] & 0x10);
    if (!data) return;
    const doRead = this.peer & 1;
    const doAck = (d[TWCR] & 0x40) !== 0;
    if (this.state & C_ADDR) {
      let msgv = doRead ? C_READ : C_WRITE;
      if (doAck) msgv |= C_ACK;
      this.state &= ~C_ACK;
      if (this.state & msgv) {
        if (doRead) {
          const r = this.dev.read(); // a selected slave answers; else TWDR keeps its value
          if (r !== null) d[TWDR] = r;
          this.delay(9, msgv & C_ACK ? 0x50 : 0x58);
        } else {
          if (this.dev.write(d[TWDR])) this.state |= C_ACK;
          this.delay(9, this.state & C_ACK ? 0x28 : 0x30);
        }
      }
    } else if (this.state) {
      this.state |= C_ADDR;
      this.peer = d[TWDR];
      this.state &= ~C_ACK;
      if (this.dev.connect(this.peer >> 1, (this.peer & 1) === 1)) this.state |= C_ACK;
      if (this.peer & 1) {
        this.state |= C_READ;
        this.delay(9, this.state & C_ACK ? 0x40 : 0x48);
      } else if (this.state & C_WRITE) {
        if (this.timing === 'simavr') this.delay(0, this.state & C_ACK ? 0x28 : 0x30);
        else this.delay(9, this.state & C_ACK ? 0x18 : 0x20);
      } else this.delay(9, this.state & C_ACK ? 0x18 : 0x20);
    }
    this.state &= ~C_WRITE;
  }
}


// ------------------------------------------------------------------ timers 0 and 1 (simavr 1.6)
// Internal clock only; modes from simavr's megax8 tables: timer0 0 normal8, 2 CTC, 3 fast PWM 8,
// 7 PWM (OCRA top); timer1 0 normal16, 4 CTC, 5-7 fast PWM 8/9/10, 8/14 PWM (ICR), 9/15 PWM
// (OCRA), 12 CTC (ICR); any other mode is simavr's "none" (top 0).
const K_NONE = 0, K_NORMAL = 1, K_CTC = 2, K_PWM = 3, K_FAST = 4;
const TOP_CONST = 0, TOP_OCRA = 1, TOP_ICR = 2;
const CS_SHIFT = [0, 0, 3, 6, 8, 10, -1, -1];

class Timer {
  constructor(m, cfg) {
    this.m = m;
    this.cfg = cfg;
    const { cpu } = m;
    this.cpu = cpu;
    this.ovf = { address: cfg.ovfVec, flagRegister: cfg.TIFR, flagMask: 1, enableRegister: cfg.TIMSK, enableMask: 1 };
    this.comp = [
      { address: cfg.compVec[0], flagRegister: cfg.TIFR, flagMask: 2, enableRegister: cfg.TIMSK, enableMask: 2, cycles: 0, r: cfg.OCRA, rh: cfg.OCRAH },
      { address: cfg.compVec[1], flagRegister: cfg.TIFR, flagMask: 4, enableRegister: cfg.TIMSK, enableMask: 4, cycles: 0, r: cfg.OCRB, rh: cfg.OCRBH },
    ];
    this.icr = cfg.ICR ? { address: cfg.icrVec, flagRegister: cfg.TIFR, flagMask: 0x20, enableRegister: cfg.TIMSK, enableMask: 0x20 } : null;
    this.div = 0;
    this.kind = K_NONE; this.top = TOP_CONST; this.size = 0;
    this.tovCycles = 0; this.tovTop = 0; this.tovBase = 0;
    this.tovEv = null; this.compEv = [null, null];
    const w = (v, old, addr) => { cpu.data[addr] = v; return true; };
    void w;
    cpu.writeHooks[cfg.TCCRA] = (v) => { this.writeCtl(cfg.TCCRA, v); return true; };
    cpu.writeHooks[cfg.TCCRB] = (v) => { this.writeCtl(cfg.TCCRB, v); return true; };
    cpu.writeHooks[cfg.OCRA] = (v) => { this.writeOcr(0, cfg.OCRA, v); return true; };
    cpu.writeHooks[cfg.OCRB] = (v) => { this.writeOcr(1, cfg.OCRB, v); return true; };
    cpu.writeHooks[cfg.TCNT] = (v) => { this.writeTcnt(v); return true; };
    cpu.readHooks[cfg.TCNT] = () => this.readTcnt();
    cpu.writeHooks[cfg.TIFR] = () => { this.writeTifr(); return true; };
  }

  get16(r, rh) { const d = this.cpu.data; return d[r] | (rh ? d[rh] << 8 : 0); }

  ocr(i) { return this.get16(this.comp[i].r, this.comp[i].rh); }

  mode() {
    const d = this.cpu.data, c = this.cfg;
    return (d[c.TCCRA] & 3) | (((d[c.TCCRB] >> 3) & (c.wide ? 3 : 1)) << 2);
  }

  cs() { return this.cpu.data[this.cfg.TCCRB] & 7; }

  writeCtl(addr, v) {
    const cs = this.cs(), mode = this.mode();
    this.cpu.data[addr] = v;
    const ncs = this.cs(), nmode = this.mode();
    if (ncs === cs && nmode === mode) return;
    if (ncs === 0) { this.div = 0; this.cancelAll(true); return; }
    this.div = 1 << CS_SHIFT[ncs]; // external clock (6, 7): not modelled
    const op = this.cfg.modes[nmode] || [K_NONE, 0, TOP_CONST];
    [this.kind, this.size, this.top] = op;
    this.modeSize = (1 << this.size) - 1;
    this.reconfigure(true);
  }

  cancelAll(clear) {
    if (clear) { this.comp[0].cycles = this.comp[1].cycles = 0; this.tovCycles = 0; }
    this.m.cancel(this.tovEv); this.tovEv = null;
    for (let i = 0; i < 2; i++) { this.m.cancel(this.compEv[i]); this.compEv[i] = null; }
  }

  reconfigure(reset) {
    this.cancelAll(true);
    let top;
    if (this.kind === K_CTC) top = this.top === TOP_ICR ? this.get16(this.cfg.ICR, this.cfg.ICRH) : this.ocr(0);
    else if (this.kind === K_PWM) top = this.top === TOP_OCRA ? this.ocr(0) : this.get16(this.cfg.ICR, this.cfg.ICRH);
    else if (this.kind === K_FAST) top = this.top === TOP_ICR ? this.get16(this.cfg.ICR, this.cfg.ICRH) : this.modeSize;
    else top = this.modeSize;
    this.configure(this.div, top, reset);
  }

  configure(prescaler, top, reset) {
    this.tovTop = top;
    this.tovCycles = prescaler * (top + 1);
    for (let i = 0; i < 2; i++) {
      const ocr = this.ocr(i);
      this.comp[i].cycles = ocr <= top ? prescaler * (ocr + 1) : 0;
    }
    if (this.tovCycles > 1) {
      const m = this.m;
      if (reset) {
        this.schedTov(m.now() + this.tovCycles);
        this.tovBase = 0;
        this.tov(m.now());
      } else {
        const orig = this.tovBase;
        this.schedTov(m.now() + this.tovCycles - (m.now() - orig));
        this.tovBase = 0;
        this.tov(orig);
      }
    }
  }

  schedTov(when) {
    this.m.cancel(this.tovEv);
    this.tovEv = this.m.periodic(when, (w) => this.tov(w), () => { this.tovEv = null; });
  }

  tov(when) {
    const m = this.m;
    const start = this.tovBase === 0;
    if (!start) m.irq.raise(this.ovf);
    this.tovBase = when;
    for (let i = 0; i < 2; i++) {
      const c = this.comp[i];
      if (!c.cycles) continue;
      if (c.cycles < this.tovCycles && c.cycles >= m.now() - when) {
        m.cancel(this.compEv[i]);
        this.compEv[i] = m.at(m.now() + c.cycles - (m.now() - when), () => { this.compEv[i] = null; this.compFire(i); });
      } else if (this.tovCycles === c.cycles && !start) this.compFire(i);
    }
    return when + this.tovCycles;
  }

  compFire(i) { this.m.irq.raise(this.comp[i]); }

  writeOcr(i, addr, v) {
    const old = this.ocr(i);
    this.cpu.data[addr] = v;
    if (this.kind === K_PWM && this.top !== TOP_OCRA) return;
    if (this.kind === K_FAST && old === this.ocr(i)) return;
    this.reconfigure(false);
  }

  writeTcnt(v) {
    const c = this.cfg;
    this.cpu.data[c.TCNT] = v;
    let tcnt = this.get16(c.TCNT, c.TCNTH);
    if (!this.tovTop) return;
    if (tcnt >= this.tovTop) tcnt = 0;
    this.cancelAll(false);
    const cycles = Math.floor((tcnt * this.tovCycles) / this.tovTop);
    if (this.tovCycles > 1) {
      const m = this.m;
      this.schedTov(m.now() + this.tovCycles - cycles);
      this.tovBase = 0;
      this.tov(m.now() - cycles);
    }
  }

  readTcnt() {
    const c = this.cfg, d = this.cpu.data;
    let t = 0;
    if (this.tovCycles) t = Math.floor(((this.m.now() - this.tovBase) * (this.tovTop + 1)) / this.tovCycles) & 0xffff;
    d[c.TCNT] = t & 0xff;
    if (c.TCNTH) d[c.TCNTH] = t >> 8;
    return d[c.TCNT];
  }

  writeTifr() {
    // simavr 1.6 clears every raised flag of the timer on any write to TIFR (and stores nothing)
    const vs = [this.ovf, this.comp[0], this.comp[1]];
    if (this.icr) vs.push(this.icr);
    for (const v of vs) if (this.cpu.data[v.flagRegister] & v.flagMask) this.m.irq.clear(v);
  }
}

const TIMER0 = {
  TCCRA: 0x44, TCCRB: 0x45, TCNT: 0x46, TCNTH: 0, OCRA: 0x47, OCRAH: 0, OCRB: 0x48, OCRBH: 0,
  TIMSK: 0x6e, TIFR: 0x35, ICR: 0, ICRH: 0, wide: false,
  ovfVec: 0x20, compVec: [0x1c, 0x1e], icrVec: 0,
  modes: { 0: [K_NORMAL, 8, TOP_CONST], 2: [K_CTC, 0, TOP_OCRA], 3: [K_FAST, 8, TOP_CONST], 7: [K_PWM, 0, TOP_OCRA] },
};
const TIMER1 = {
  TCCRA: 0x80, TCCRB: 0x81, TCNT: 0x84, TCNTH: 0x85, OCRA: 0x88, OCRAH: 0x89, OCRB: 0x8a, OCRBH: 0x8b,
  TIMSK: 0x6f, TIFR: 0x36, ICR: 0x86, ICRH: 0x87, wide: true,
  ovfVec: 0x1a, compVec: [0x16, 0x18], icrVec: 0x14,
  modes: {
    0: [K_NORMAL, 16, TOP_CONST], 4: [K_CTC, 0, TOP_OCRA], 5: [K_FAST, 8, TOP_CONST], 6: [K_FAST, 9, TOP_CONST],
    7: [K_FAST, 10, TOP_CONST], 8: [K_PWM, 0, TOP_ICR], 9: [K_PWM, 0, TOP_OCRA], 12: [K_CTC, 0, TOP_ICR],
    14: [K_PWM, 0, TOP_ICR], 15: [K_PWM, 0, TOP_OCRA],
  },
};

// ------------------------------------------------------------------ the machine
/**
 * The firmware on an emulated ATmega328P with the GY-87, a serial port and three servos.
 *
 * @param {string} hexText Intel HEX of the firmware (firmware/build/basecomp.hex)
 * @param {object} opts seed (noise seed, default 1), timing ('simavr' | 'bus'), magnetometer
 *   ('hmc5883l' | 'qmc5883l'), sensorModel ('thesis' | 'datasheet'), calibrated (datasheet: no
 *   accelerometer offsets, no hull iron), thesisCalibration (the thesis's EEPROM record),
 *   onSerial(byte, cycle), onRx(byte, cycle) (a byte into the UART: the host's or the
 *   gyrocompass's), onServo(channel 1..3, width_us, t_rise_s), onMarker(value, cycle)
 */
export class Machine {
  constructor(hexText, opts = {}) {
    this.opts = opts;
    this.timing = opts.timing || 'simavr';
    this.flash = parseHex(hexText);
    this.cycleBase = 0; // cycles of earlier runs (before a reset): time never goes back
    this.gy = new GY87(() => this.now(), F_CPU, opts.seed ?? 1, opts.magnetometer ?? 'hmc5883l',
      { sensorModel: opts.sensorModel ?? 'thesis', calibrated: !!opts.calibrated });
    this.onSerial = opts.onSerial || null;
    this.onRx = opts.onRx || null;
    // the ship's gyrocompass (gyrocompass()): off until asked; its noise follows the seed
    this.gc = { hz: 0, noise: 0, bias: 0, next: 0, sent: 0, deferred: 0, event: null, rng: new GyrocompassRng(this.gy.seed) };
    this.hostInLine = false; // the host has sent part of a line (not yet its EOL)
    this.onServo = opts.onServo || null;
    this.onMarker = opts.onMarker || null;
    this.eepromMem = new Uint8Array(1024).fill(0xff); // erased; kept across resets
    if (opts.thesisCalibration) this.eepromMem.set(thesisCalibrationRecord(), CAL_RECORD_ADDR);
    this.servo = [0, 1, 2].map(() => ({ rise: -1, lastRise: -1, high: false, width: 0, period: 0, pulses: 0 }));
    this.build();
  }

  build() {
    const cpu = new CPU(new Uint16Array(this.flash.buffer.slice(0)), 0x800);
    this.cpu = cpu;
    this.events = []; // sorted {when, fn, periodic, done}
    this.nextAt = Infinity; // when of events[0]
    this.irq = new Interrupts(cpu);
    this.timers = [new Timer(this, TIMER0), new Timer(this, TIMER1)]; // timer2: unused by the firmware
    this.portB = new AVRIOPort(cpu, portBConfig);
    this.portC = new AVRIOPort(cpu, portCConfig);
    // SDA (PC4) and SCL (PC5) idle high (the GY-87's pull-ups): the firmware's bus clear
    // (protocol 3) reads them as port pins at start-up and finds the bus free
    this.portC.setPin(4, true);
    this.portC.setPin(5, true);
    this.portD = new AVRIOPort(cpu, portDConfig);
    this.usart = new Usart(this, this.timing === 'simavr' ? 1 : 0);
    this.usart.onByte = (b, c) => { if (this.onSerial) this.onSerial(b, c); };
    this.twi = new Twi(this, this.gy, this.timing);
    this.eeprom = new Eeprom(this, this.eepromMem);
    this.portB.addListener((value) => this.pins(value));
    cpu.writeHooks[GPIOR0] = (v) => { cpu.data[GPIOR0] = v; if (this.onMarker) this.onMarker(v, this.now()); return true; };
    this.gy.reset();
  }

  /** Absolute emulated cycle count (the start of the instruction being executed). */
  now() { return this.cycleBase + this.cpu.cycles; }

  seconds() { return this.now() / F_CPU; }

  // simavr-style cycle timers (the avr8js clock-event list drives avr8js's own timers)
  at(when, fn) {
    const e = { when, fn, periodic: null, done: null };
    this.insert(e);
    return e;
  }

  periodic(when, fn, done) {
    const e = { when, fn: null, periodic: fn, done };
    this.insert(e);
    return e;
  }

  insert(e) {
    const ev = this.events;
    let i = ev.length;
    while (i > 0 && ev[i - 1].when > e.when) i--;
    ev.splice(i, 0, e);
    this.nextAt = ev[0].when;
  }

  cancel(e) {
    if (!e) return;
    const i = this.events.indexOf(e);
    if (i >= 0) this.events.splice(i, 1);
    this.nextAt = this.events.length ? this.events[0].when : Infinity;
  }

  processTimers() {
    const ev = this.events;
    const now = this.now();
    while (ev.length && ev[0].when <= now) {
      const e = ev.shift();
      if (e.periodic) {
        let when = e.when;
        do {
          const w = e.periodic(when);
          when = w > when ? w : 0;
        } while (when && when <= now);
        if (when) { e.when = when; this.insert(e); } else if (e.done) e.done();
      } else e.fn();
    }
    this.nextAt = ev.length ? ev[0].when : Infinity;
  }

  pins(value) {
    const c = this.now();
    for (let i = 0; i < 3; i++) {
      const s = this.servo[i];
      const hi = (value >> (1 + i)) & 1;
      if (hi && !s.high) {
        s.high = true;
        s.lastRise = s.rise;
        s.rise = c;
      } else if (!hi && s.high) {
        s.high = false;
        if (s.rise < 0) continue;
        s.width = ((c - s.rise) * 1e6) / F_CPU;
        s.period = s.lastRise >= 0 ? ((s.rise - s.lastRise) * 1e6) / F_CPU : 0;
        s.pulses++;
        if (this.onServo) this.onServo(i + 1, s.width, s.rise / F_CPU);
      }
    }
  }

  /** Joint angles (degrees) of the last pulses: 90 - servo position (the sketch's map). */
  joints() {
    return this.servo.map((s) => HW_SERVO_JOINT_LIMIT_DEG - ((s.width - SERVO_MIN_US) * HW_SERVO_POSITION_RANGE_DEG) / (SERVO_MAX_US - SERVO_MIN_US));
  }

  /** Run until the absolute cycle count reaches `until` (at an instruction boundary). */
  runUntil(until) {
    const { cpu, irq } = this;
    const data = cpu.data, prog = cpu.progMem;
    const base = this.cycleBase;
    const target = until - base;
    while (cpu.cycles < target) {
      const iBefore = data[SREG] & 0x80;
      const op = prog[cpu.pc];
      avrInstruction(cpu);
      if ((op & 0xff00) === 0x9800) cpu.cycles++; // CBI takes 2 cycles (avr8js 0.21.1 counts 1)
      if (cpu.nextClockEvent !== null) this.clockEvents();
      const iNow = data[SREG] & 0x80;
      if (iNow !== iBefore) irq.state = iNow ? -2 : 0; // simavr's avr_sreg_set(S_I, ...)
      if (this.nextAt <= base + cpu.cycles) this.processTimers();
      if (irq.state !== 0) irq.serviceNow();
    }
  }

  /** avr8js's own clock events (none of the peripherals used here schedules any). */
  clockEvents() {
    const { cpu } = this;
    let ce = cpu.nextClockEvent;
    while (ce && ce.cycles <= cpu.cycles) {
      ce.callback();
      cpu.nextClockEvent = ce.next;
      ce = cpu.nextClockEvent;
    }
  }

  runSeconds(s) { this.runUntil(this.now() + Math.round(s * F_CPU)); }

  /** Bytes from the host, entering the UART now (as the harness feeds its pty's bytes). */
  send(bytes) {
    let n = 0;
    for (const b of bytes) {
      const v = typeof b === 'string' ? b.charCodeAt(0) : b;
      if (this.rx1(v)) n++;
      // between lines after an EOL or a command complete at its letter (the harness's rule)
      if (v === 13 || v === 10) this.hostInLine = false;
      else if (!this.hostInLine && !HOST_COMPLETE.includes(String.fromCharCode(v))) this.hostInLine = true;
    }
    return n;
  }

  rx1(v) {
    const ok = this.usart.input1(v);
    if (ok && this.onRx) this.onRx(v, this.now());
    return ok;
  }

  /**
   * The ship's gyrocompass on the serial line (the harness's `gyrocompass HZ NOISE BIAS`):
   * `$HEHDT,<deg>,T*hh` of the true heading (-yaw, degrees clockwise from north) plus `biasDeg`
   * and seeded white noise of `noiseDeg` RMS, `hz` sentences per emulated second, from now;
   * `hz` 0 or null: off. A sentence waits while a host line is partly received or host bytes
   * wait in the UART, so that neither is spliced into the other. Returns the counters.
   */
  gyrocompass(hz, noiseDeg = 0, biasDeg = 0) {
    const gc = this.gc;
    if (!hz) {
      gc.hz = 0;
      this.cancel(gc.event); gc.event = null;
    } else {
      checkGyrocompass(hz, noiseDeg, biasDeg);
      Object.assign(gc, { hz, noise: noiseDeg, bias: biasDeg, next: this.now() });
      this.armGyrocompass(gc.next);
    }
    return { hz: gc.hz, noise: gc.noise, bias: gc.bias, sent: gc.sent, deferred: gc.deferred };
  }

  armGyrocompass(when) {
    this.cancel(this.gc.event);
    this.gc.event = this.at(Math.max(when, this.now()), () => this.gyrocompassService());
  }

  gyrocompassService() {
    const gc = this.gc, now = this.now();
    gc.event = null;
    if (!(gc.hz > 0)) return;
    if (this.usart.input.length > 0 || this.hostInLine) {
      gc.deferred++; // a host line is on its way: send after it
      this.armGyrocompass(now + POLL_CYCLES);
      return;
    }
    const period = Math.round(F_CPU / gc.hz);
    gc.next += period;
    if (gc.next <= now) gc.next = now + period;
    this.armGyrocompass(gc.next);
    if (this.gy.source === SRC_COUNTS) return; // replayed counts: no true heading
    const yaw = this.gy.attitude((now - this.gy.originCycle) / F_CPU).att[2];
    const noise = gc.noise > 0 ? gc.rng.normal(gc.noise) : 0;
    for (const ch of hdtSentence(-yaw * 180.0 / Math.PI + gc.bias + noise)) this.rx1(ch.charCodeAt(0));
    gc.sent++;
  }

  /** MCU reset (a UNO's DTR): the board keeps its attitude source, the clock goes on. */
  reset() {
    if (this.gy.source === 0) this.gy.att = this.gy.attitudeNow();
    this.cycleBase = this.now();
    this.build();
    this.gy.originCycle = this.now();
    for (const s of this.servo) { s.high = false; s.rise = s.lastRise = -1; s.pulses = 0; }
    this.hostInLine = false;
    if (this.gc.hz > 0) this.armGyrocompass(this.gc.next); // the ship's gyrocompass goes on
  }
}
