"""`python -m tfs_cli` is `tfs`."""

from tfs_cli.cli.app import main

main()
