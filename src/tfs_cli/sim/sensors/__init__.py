"""Sensor models of the cell: wrist F/T, dual-finger marker tactile, wrist RGB camera."""
