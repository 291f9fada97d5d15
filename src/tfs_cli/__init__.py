"""tfs: TacForeSight in simulation — record, train, benchmark and report force/tactile policies.

Importing the package pins numpy's SIMD kernels at AVX2 (x86-64 level 3) before numpy loads: with its
AVX-512 kernels a Zen 5 host ended one Precision Locking demo (seed 120) a frame before a Zen 3 host
did, so a run continued on another machine could not collect its recorded data again. A value of
`NPY_DISABLE_CPU_FEATURES` set by the user is kept (docs/cli.md, `tfs collect`).
"""

import os

__version__ = "0.1.0"

NUMPY_SIMD_OFF = "X86_V4 AVX512_ICL AVX512_SPR"   # numpy's dispatch targets above AVX2 (numpy >= 2.4 names)
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", NUMPY_SIMD_OFF)
