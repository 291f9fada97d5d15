"""Factories for `tfs bench --policy tests.user_policy:NAME` in tests/test_envs.py."""

from tfs_cli.bench.expert import ExpertPolicy


def scripted(setting: str, preset: dict) -> ExpertPolicy:
    """The built-in `expert` method's runtime, benched as a user policy."""
    return ExpertPolicy(preset["sim"]["rates"]["frame_hz"])


def broken(setting: str, preset: dict):
    raise ValueError(f"no weights for {setting}")


def actless(setting: str, preset: dict) -> object:
    return object()
