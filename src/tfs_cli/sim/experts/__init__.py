"""Scripted experts: privileged-state demonstrators for each task."""
