"""The `tfs` command line: one small typer module per command group."""
