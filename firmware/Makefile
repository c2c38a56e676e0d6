# Firmware build without the Arduino IDE: Debian's gcc-avr + avr-libc + arduino-core-avr.
#   make            build/basecomp.elf + .hex, print flash/SRAM use, fail over budget
#   make host       host (g++) test driver and, if clang++ has libFuzzer, the protocol fuzzer
#   make clean
# Called from the top Makefile as `make -s -C firmware`.
SKETCH    := basecomp
MCU       := atmega328p
F_CPU     := 16000000L
ARDUINO   ?= /usr/share/arduino/hardware/arduino/avr
CORE_DIR  := $(ARDUINO)/cores/arduino
VARIANT   := $(ARDUINO)/variants/standard
BUILD     := build
# The UNO's limit: 32 256 B of the 32 KB flash, the top 512 B (0x7E00-0x7FFF) being the optiboot
# bootloader `make upload` flashes through (issue 22; tests/test_budget.py checks it against the
# bootloader image). Issues 11 and 13 aimed at 28 KB: with both (onboard pointing + onboard
# estimator) the sketch needed 29.7 KB over the Arduino Wire library; the own small TWI master
# (basecomp/i2c_regs.cpp) brought it back to 27.6 KB, with the usual flags (no -mrelax, no
# -mcall-prologues).
FLASH_MAX := 32256
# 1.5 KB of static SRAM (.data + .bss) of the 2 KB: the stack needs the rest; the emulated
# prototype measures its high-water mark (Twin.stack(): >= 256 B stay free in every mode,
# tests/test_budget.py)
SRAM_MAX  := 1536

CC   := avr-gcc
CXX  := avr-g++
AR   := avr-gcc-ar
OBJCOPY := avr-objcopy
SIZE := avr-size

# SERIAL_TX_BUFFER_SIZE=128: a stream row (up to 83 B) must fit the transmit buffer (core: 64)
DEFS   := -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DARDUINO=10807 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
          -DDECIMAL_DIG=9 -DSERIAL_TX_BUFFER_SIZE=128
INCS   := -I$(CORE_DIR) -I$(VARIANT) -I$(SKETCH)
# SIZEFLAGS: -mrelax (the linker turns call/jmp into rcall/rjmp) and -mstrict-X, which only the
# command line can give; the code-generation options live in basecomp/size_opt.h, which every
# translation unit includes first, so that the Arduino IDE compiles the same code. `make ide-size`
# builds with the IDE's flags (no SIZEFLAGS) into build-ide/ and fails over the same budget
# (README.md "Flash budget").
SIZEFLAGS := -mrelax -mstrict-X
COMMON := $(DEFS) $(INCS) -Os -g -flto -ffunction-sections -fdata-sections -MMD -MP $(SIZEFLAGS)
CFLAGS   := $(COMMON) -std=gnu11 -fno-fat-lto-objects -w
CXXFLAGS := $(COMMON) -std=gnu++11 -fpermissive -fno-exceptions -fno-threadsafe-statics \
            -fno-fat-lto-objects -w
SKFLAGS  := $(COMMON) -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -Wall -Wextra
ASFLAGS  := $(DEFS) $(INCS) -x assembler-with-cpp -flto -MMD
LDFLAGS  := -mmcu=$(MCU) -Os -flto -fuse-linker-plugin -Wl,--gc-sections $(SIZEFLAGS)

CORE_C   := $(wildcard $(CORE_DIR)/*.c)
CORE_CXX := $(wildcard $(CORE_DIR)/*.cpp)
CORE_S   := $(wildcard $(CORE_DIR)/*.S)
CORE_OBJ := $(patsubst %,$(BUILD)/core/%.o,$(notdir $(CORE_C) $(CORE_CXX) $(CORE_S)))
vpath %.c   $(CORE_DIR)
vpath %.cpp $(CORE_DIR)
vpath %.S   $(CORE_DIR)

SK_CPP := $(wildcard $(SKETCH)/*.cpp)
SK_OBJ := $(BUILD)/sketch/$(SKETCH).ino.o $(patsubst $(SKETCH)/%.cpp,$(BUILD)/sketch/%.o,$(SK_CPP))

ELF := $(BUILD)/$(SKETCH).elf
HEX := $(BUILD)/$(SKETCH).hex

.PHONY: all size ide-size host qfilter-lib clean
all: $(HEX) size

$(BUILD)/core/%.c.o: %.c | $(BUILD)/core
	$(CC) $(CFLAGS) -c $< -o $@
$(BUILD)/core/%.cpp.o: %.cpp | $(BUILD)/core
	$(CXX) $(CXXFLAGS) -c $< -o $@
$(BUILD)/core/%.S.o: %.S | $(BUILD)/core
	$(CC) $(ASFLAGS) -c $< -o $@
# flags live here: a changed Makefile rebuilds everything
$(CORE_OBJ) $(SK_OBJ): Makefile

$(BUILD)/core.a: $(CORE_OBJ)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/sketch/$(SKETCH).ino.o: $(SKETCH)/$(SKETCH).ino | $(BUILD)/sketch
	$(CXX) $(SKFLAGS) -x c++ -c $< -o $@
$(BUILD)/sketch/%.o: $(SKETCH)/%.cpp | $(BUILD)/sketch
	$(CXX) $(SKFLAGS) -c $< -o $@

$(ELF): $(SK_OBJ) $(BUILD)/core.a
	$(CC) $(LDFLAGS) $(SK_OBJ) $(BUILD)/core.a -lm -o $@
$(HEX): $(ELF)
	$(OBJCOPY) -O ihex -R .eeprom $< $@

# Flash = .text + .data, static SRAM = .data + .bss (what avr-size -C calls Program / Data).
size: $(ELF)
	@set -e; eval $$($(SIZE) -A $(ELF) | awk '$$1==".text"{t=$$2} $$1==".data"{d=$$2} \
	  $$1==".bss"{b=$$2} END{if (t > 0) printf "flash=%d sram=%d", t+d, d+b}'); \
	if [ -z "$$flash" ]; then echo "FAIL: no .text size from $(SIZE) -A $(ELF)" >&2; exit 1; fi; \
	printf 'firmware %s: flash %d / %d B (budget), static SRAM %d / %d B (budget)\n' \
	  $(ELF) $$flash $(FLASH_MAX) $$sram $(SRAM_MAX); \
	if [ $$flash -gt $(FLASH_MAX) ]; then echo "FAIL: flash $$flash B > $(FLASH_MAX) B" >&2; exit 1; fi; \
	if [ $$sram -gt $(SRAM_MAX) ]; then echo "FAIL: static SRAM $$sram B > $(SRAM_MAX) B" >&2; exit 1; fi

$(BUILD)/core $(BUILD)/sketch $(BUILD)/host:
	mkdir -p $@

# ---- host side: the pure modules with the host compiler ----------------------------------
PURE     := attitude kalman estimator protocol format servo_map health ik_closed pointing qfilter qfilter_step lever_arm \
            magnetometer qmc5883l calib
PURE_SRC := $(patsubst %,$(SKETCH)/%.cpp,$(PURE))
HOSTCXX  ?= g++
HOSTFLAGS := -std=c++17 -O2 -g -Wall -Wextra -Werror -ffp-contract=off -I$(SKETCH)
FUZZCXX  ?= clang++-14
FUZZFLAGS := -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined \
             -fno-sanitize-recover=undefined -ffp-contract=off -I$(SKETCH)

QF_LIB := $(BUILD)/host/libqfilter.so
host: $(BUILD)/host/hostcheck $(BUILD)/host/fuzz_protocol $(QF_LIB)

# The onboard orientation estimator (qfilter.cpp) as a host shared library for
# thesis_lib.estimators.orientation (ctypes): the same source as the firmware's, parameters at run time.
qfilter-lib: $(QF_LIB)
$(QF_LIB): $(SKETCH)/qfilter.cpp $(SKETCH)/qfilter.h | $(BUILD)/host
	$(HOSTCXX) $(HOSTFLAGS) -fPIC -shared -DQF_RUNTIME_PARAMS $(SKETCH)/qfilter.cpp -o $@

$(BUILD)/host/hostcheck: host/hostcheck.cpp $(PURE_SRC) $(wildcard $(SKETCH)/*.h) | $(BUILD)/host
	$(HOSTCXX) $(HOSTFLAGS) host/hostcheck.cpp $(PURE_SRC) -lm -o $@

# The fuzzer is optional on machines without libFuzzer: a stub that says so.
$(BUILD)/host/fuzz_protocol: host/fuzz_protocol.cpp $(PURE_SRC) $(wildcard $(SKETCH)/*.h) | $(BUILD)/host
	@if command -v $(FUZZCXX) >/dev/null 2>&1; then \
	  $(FUZZCXX) $(FUZZFLAGS) host/fuzz_protocol.cpp $(PURE_SRC) -lm -o $@; \
	else echo "fuzz: $(FUZZCXX) not found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 1; fi

# The sketch as the Arduino IDE builds it (platform.txt's flags: no -mrelax, no -mstrict-X), in
# its own build directory; fails over the same flash/SRAM budget.
ide-size:
	$(MAKE) --no-print-directory BUILD=build-ide SIZEFLAGS= all

clean:
	rm -rf $(BUILD) build-ide

-include $(wildcard $(BUILD)/core/*.d $(BUILD)/sketch/*.d)
