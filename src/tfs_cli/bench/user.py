"""`tfs bench --policy TARGET [--name NAME]`: bench a policy the package does not ship.

TARGET is `module.path:factory` or `path/to/file.py:factory`; `factory(setting, preset)` (the
task setting's name and the preset dict) returns an object with the runtime interface
(docs/interfaces.md): `reset(seeds)`, `act(observation) -> (B, 7)`, optionally `needs_rgb`
(default True: it receives the image), `last_latency`, `privileged` and `done` as the experts
use them. Workers import TARGET themselves (only the string travels to them), from the folder
the bench was started in, which is put on `sys.path` as `python -m` would.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from tfs_cli.errors import TfsError, first_line
from tfs_cli.vocabulary import METHODS

NAME = re.compile(r"\w[\w.-]*")        # a method name: a folder of videos/ and a record's `method`
DOTTED = re.compile(r"\w+(\.\w+)*")


@dataclass(frozen=True)
class UserPolicy:
    """A `--policy`: recorded as `name`, built by `target` imported with `root` on sys.path."""

    name: str
    target: str
    root: str


def user_policy(target: str, name: str | None = None) -> UserPolicy:
    """Check the form of `--policy TARGET` and `--name` (default: the factory's name)."""
    module, _, attribute = target.rpartition(":")
    is_file = module.endswith(".py")
    if not (is_file or DOTTED.fullmatch(module)) or not DOTTED.fullmatch(attribute):
        raise TfsError(f"--policy {target!r}: give module.path:factory or path/to/file.py:factory")
    if is_file:
        module = str(Path(module).resolve())         # workers may start elsewhere (Ray)
    name = name or attribute.rpartition(".")[2]
    if not NAME.fullmatch(name):
        raise TfsError(f"--name {name!r}: use letters, digits, _, . and - (it names records and video folders)")
    if name in METHODS:
        raise TfsError(f"--name {name}: a built-in method has that name: give the policy another --name")
    return UserPolicy(name, f"{module}:{attribute}", str(Path.cwd()))


def load_factory(policy: UserPolicy):
    """Import the factory of `policy` (TfsError naming what is missing)."""
    module_name, _, attribute = policy.target.rpartition(":")
    if module_name.endswith(".py") and not Path(module_name).is_file():
        raise TfsError(f"--policy {policy.target}: {module_name} does not exist")
    try:
        factory = _import(module_name, policy.root)
    except ModuleNotFoundError as exc:
        raise TfsError(f"--policy {policy.target}: {first_line(exc)}: check the module path, or start the bench "
                       "in the folder that holds it") from None
    except Exception as exc:
        raise TfsError(f"--policy {policy.target}: importing {module_name} raised {type(exc).__name__}: "
                       f"{first_line(exc)}") from None
    for part in attribute.split("."):
        if not hasattr(factory, part):
            raise TfsError(f"--policy {policy.target}: {module_name} has no attribute {attribute!r}")
        factory = getattr(factory, part)
    if not callable(factory):
        raise TfsError(f"--policy {policy.target}: {attribute} is not callable: give a function or class "
                       "that returns the policy")
    return factory


def _import(module_name: str, root: str):
    """A module by dotted name (`root` first on sys.path) or by file path."""
    if not module_name.endswith(".py"):
        if root not in sys.path:
            sys.path.insert(0, root)
        return importlib.import_module(module_name)
    name = "tfs_user_" + re.sub(r"\W", "_", module_name)
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, module_name)
        module = sys.modules[name] = importlib.util.module_from_spec(spec)    # dataclasses look it up
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[name]
            raise
    return sys.modules[name]


def make_user_policy(policy: UserPolicy, setting: str, preset: dict):
    """The policy `factory(setting, preset)` returns, checked for the runtime interface."""
    factory = load_factory(policy)
    try:
        made = factory(setting, preset)
    except Exception as exc:
        raise TfsError(f"--policy {policy.target}: the factory raised on {setting}: {type(exc).__name__}: "
                       f"{first_line(exc)}") from None
    missing = [m for m in ("reset", "act") if not callable(getattr(made, m, None))]
    if missing:
        raise TfsError(f"--policy {policy.target}: the factory returned a {type(made).__name__} without "
                       f"{' or '.join(missing)}: return an object with reset(seeds) and act(observation) -> (B, 7)")
    return made


def check_user_policies(policies: dict[str, UserPolicy], cells: list[tuple[str, str]], preset: dict) -> None:
    """Build every user policy once per setting it runs on, before anything runs, so a bad one is
    one error line and no results folder."""
    for method, setting in cells:
        if method in policies:
            make_user_policy(policies[method], setting, preset)
