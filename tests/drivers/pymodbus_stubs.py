"""Stand-ins for pyserial and serial_asyncio, imported before pymodbus by the interop scripts.

pymodbus 3.0.0rc1 imports them at module level even for TCP, and Debian installs python3-pymodbus
without them (they are only recommended). TCP never touches them, so empty modules stand in
when they are absent.
"""
import sys
import types

for missing in ("serial", "serial_asyncio"):
    try:
        __import__(missing)
    except ImportError:
        stub = types.ModuleType(missing)
        stub.create_serial_connection = None
        sys.modules[missing] = stub
