"""Layer devices: the prototype, real or emulated.

The wire protocol as types and parsers, the driver (one ``Prototype`` for the serial board and
the emulated one), the emulated prototype (the real firmware on simavr), and the I2C trace.
"""
