"""The shipped task settings, one YAML file each (package data): what `tfs tasks` lists and every
`--task NAME` reads (tfs_cli.sim.tasks.spec)."""
