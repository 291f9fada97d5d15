"""Policies at run time: the inputs every method reads, the method registry, the runtime interface."""
