"""The learned and reference methods, one folder each — its network (`model.py`), its run-time wrapper
(`runtime.py`, where it has its own) and its registration (`__init__.py`) — with the registry and
`load_policy`, which turns a run folder into the runtime policy."""
