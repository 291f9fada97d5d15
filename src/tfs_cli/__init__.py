"""tfs: TacForeSight in simulation — record, train, benchmark and report force/tactile policies."""

__version__ = "0.1.0"
