"""The training loop (devices, schedules, checkpoints, resume) and the per-model recipes."""
