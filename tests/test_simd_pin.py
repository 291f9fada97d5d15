"""The same seed gives the same episode on any x86-64 host: importing tfs_cli turns numpy's AVX-512
kernels off before numpy loads (an AVX-512 host ended a recorded demo a frame early)."""

import os
import subprocess
import sys

from tfs_cli import NUMPY_SIMD_OFF

PROBE = ("import os, tfs_cli, numpy\n"
         "from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__\n"
         "print(os.environ['NPY_DISABLE_CPU_FEATURES'])\n"
         "print(' '.join(f for f in __cpu_dispatch__ if __cpu_features__[f]))\n")


def _probe(**env: str) -> list[str]:
    base = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    return subprocess.run([sys.executable, "-c", PROBE], env=base | env, capture_output=True, text=True,
                          check=True).stdout.splitlines()


def test_importing_tfs_turns_numpys_avx512_kernels_off():
    pinned, in_use = _probe()
    assert pinned == NUMPY_SIMD_OFF
    assert not set(in_use.split()) & set(NUMPY_SIMD_OFF.split())


def test_a_users_own_setting_is_kept():
    assert _probe(NPY_DISABLE_CPU_FEATURES="X86_V4")[0] == "X86_V4"
