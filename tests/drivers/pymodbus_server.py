#!/usr/bin/python3
"""An independent Modbus TCP server (Debian's pymodbus) for the interop test of our client.

Writes one value of every type in every byte/word order into the holding and the input bank,
encoded by pymodbus's own BinaryPayloadBuilder, prints a JSON manifest line (port and values),
then serves until stdin closes.
"""
import asyncio
import json
import sys

import pymodbus_stubs  # noqa: F401  (before pymodbus: stand-ins for pyserial)

from pymodbus.constants import Endian
from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.payload import BinaryPayloadBuilder
from pymodbus.server.async_io import ModbusTcpServer

ORDERS = {  # our name -> (byte order inside a word, word order)
    "ABCD": (Endian.Big, Endian.Big),
    "CDAB": (Endian.Big, Endian.Little),
    "BADC": (Endian.Little, Endian.Big),
    "DCBA": (Endian.Little, Endian.Little),
}
ADDERS = {"int16": "add_16bit_int", "uint16": "add_16bit_uint", "int32": "add_32bit_int",
          "uint32": "add_32bit_uint", "float32": "add_32bit_float", "float64": "add_64bit_float"}
# Different values in the two banks, so reading the wrong bank (FC 3 for FC 4) shows.
VALUES = {
    "holding": {"int16": -12345, "uint16": 54321, "int32": -123456789, "uint32": 3456789012,
                "float32": 0.1234, "float64": -0.123456789012345},
    "input": {"int16": 321, "uint16": 65535, "int32": 2000000001, "uint32": 7,
              "float32": -1.5e-4, "float64": 6.02214076e23},
}


def build(function):
    registers, manifest = [], []
    for type_name, value in VALUES[function].items():
        for order, (byteorder, wordorder) in ORDERS.items():
            builder = BinaryPayloadBuilder(byteorder=byteorder, wordorder=wordorder)
            getattr(builder, ADDERS[type_name])(value)
            manifest.append({"function": function, "address": len(registers), "type": type_name,
                             "order": order, "value": value})
            registers.extend(builder.to_registers())
    return registers, manifest


async def main():
    holding, manifest = build("holding")
    inputs, manifest_input = build("input")
    manifest += manifest_input
    # zero_mode: address 0 is register 0, as on the wire (pymodbus otherwise shifts by one).
    slave = ModbusSlaveContext(
        hr=ModbusSequentialDataBlock(0, holding),
        ir=ModbusSequentialDataBlock(0, inputs),
        zero_mode=True,
    )
    context = ModbusServerContext(slaves=slave, single=True)
    server = ModbusTcpServer(context, address=("127.0.0.1", 0), allow_reuse_address=True)
    task = asyncio.ensure_future(server.serve_forever())
    while server.server is None:
        await asyncio.sleep(0.01)
    port = server.server.sockets[0].getsockname()[1]
    print(json.dumps({"port": port, "values": manifest}), flush=True)
    loop = asyncio.get_running_loop()
    await loop.run_in_executor(None, sys.stdin.read)  # until the test closes our stdin
    task.cancel()


asyncio.run(main())
