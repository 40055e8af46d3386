# drivers: instrument protocols (Modbus RTU/TCP, serial line) and the simulated station.
