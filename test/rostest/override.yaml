# A user override, as inspection.launch config:=FILE loads it: faster command rate for the Bebop.
drone:
  command:
    rate_hz: 25.0
