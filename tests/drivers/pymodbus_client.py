#!/usr/bin/python3
"""An independent Modbus TCP client (Debian's pymodbus) reading our simulator's register map.

Usage: pymodbus_client.py PORT. Prints one JSON object: the decoded values of the documented
map (docs/instruments.md), whether both banks agree, and the exception code for an address
outside the map.
"""
import json
import sys

import pymodbus_stubs  # noqa: F401  (before pymodbus: stand-ins for pyserial)

from pymodbus.client import ModbusTcpClient
from pymodbus.constants import Endian
from pymodbus.payload import BinaryPayloadDecoder

ORDERS = {"ABCD": (Endian.Big, Endian.Big), "CDAB": (Endian.Big, Endian.Little),
          "BADC": (Endian.Little, Endian.Big), "DCBA": (Endian.Little, Endian.Little)}
MAP = [  # name, address, count, decoder method, order
    ("global_wm2", 0, 2, "decode_32bit_float", "ABCD"),
    ("diffuse_wm2", 2, 2, "decode_32bit_float", "ABCD"),
    ("direct_normal_wm2", 4, 2, "decode_32bit_float", "ABCD"),
    ("reflected_wm2", 6, 2, "decode_32bit_float", "ABCD"),
    ("temperature_centi_c", 8, 1, "decode_16bit_int", "ABCD"),
    ("uvi_centi", 9, 1, "decode_16bit_uint", "ABCD"),
    ("med_per_hour_milli", 10, 1, "decode_16bit_int", "ABCD"),
    ("global_centi_mwm2", 11, 2, "decode_32bit_int", "CDAB"),
    ("seconds_of_day", 13, 2, "decode_32bit_uint", "BADC"),
    ("global_501a_volt", 15, 2, "decode_32bit_float", "DCBA"),
    ("global_wm2_f64", 17, 4, "decode_64bit_float", "ABCD"),
    ("diffuse_wm2_f64", 21, 4, "decode_64bit_float", "DCBA"),
    ("night", 25, 1, "decode_16bit_uint", "ABCD"),
]

client = ModbusTcpClient("127.0.0.1", port=int(sys.argv[1]), timeout=3)
assert client.connect(), "cannot connect"
inp = client.read_input_registers(0, 26, slave=1)
hold = client.read_holding_registers(0, 26, slave=1)
out = {"banks_equal": inp.registers == hold.registers}
for name, address, count, method, order in MAP:
    byteorder, wordorder = ORDERS[order]
    decoder = BinaryPayloadDecoder.fromRegisters(inp.registers[address:address + count],
                                                 byteorder=byteorder, wordorder=wordorder)
    out[name] = getattr(decoder, method)()
bad = client.read_input_registers(100, 2, slave=1)
out["exception_code_outside_map"] = getattr(bad, "exception_code", None)
client.close()
print(json.dumps(out), flush=True)
