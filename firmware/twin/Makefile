# The emulated prototype's harness: firmware/twin/build/twin, linked against Debian's libsimavr.
# Called by the top Makefile as `make -s -C firmware/twin` after the firmware is built.
CC ?= cc
CFLAGS ?= -O2 -g -std=gnu11 -Wall -Wextra -Wno-unused-parameter
CPPFLAGS += -I../basecomp	# hw_facts.h: the hardware facts generated from firmware/hardware.json
LDLIBS = -lsimavr -lutil -lm
BUILD = build
SRC = twin.c gy87.c i2c_trace.c servo_model.c fastidle.c
HDR = gy87.h i2c_trace.h servo_model.h fastidle.h ../basecomp/hw_facts.h

# the emulated UNO's real bootloader (boot.h)
SRC += boot.c
HDR += boot.h

all: $(BUILD)/twin

$(BUILD)/twin: $(SRC) $(HDR) Makefile
	@mkdir -p $(BUILD)
	@test -f /usr/include/simavr/sim_avr.h || { echo "twin: simavr headers missing (apt-get install simavr libsimavr-dev)"; exit 1; }
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $(SRC) $(LDLIBS)

clean:
	rm -rf $(BUILD)

.PHONY: all clean
