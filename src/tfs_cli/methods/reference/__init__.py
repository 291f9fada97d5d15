"""The reference methods `zero`, `mean` and `replay` (`runtime.py`); `tfs_cli.train.reference` fits the last two."""
