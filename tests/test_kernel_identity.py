# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The same numbers under two BLAS kernels: headless scenarios and an identification with
its closed loops (`rip ident compare`), each setting in a process of its own, compared bit
for bit.

benchmarks/kernel_identity.py is the tool (the five kernels of the results page, another
CPU emulated, the sweep and the identification); this runs its quick set under this
machine's own OPENBLAS_CORETYPE and under Prescott's kernels (SSE3: any x86-64 runs them),
and checks that the two processes really ran different kernels, or the test proves nothing.
"""

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / 'benchmarks' / 'kernel_identity.py'


@pytest.mark.skipif(platform.machine() != 'x86_64', reason="OpenBLAS's x86-64 kernel names")
def test_outputs_are_bitwise_identical_under_two_blas_kernels():
    other = 'Nehalem' if os.environ.get('OPENBLAS_CORETYPE', '').lower() == 'prescott' else (
        'Prescott')
    done = subprocess.run([sys.executable, str(SCRIPT), '--quick', '--kernels', 'inherited',
                           other], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    cores = figures['openblas_cores']
    assert cores['inherited'] != cores[other], cores
    assert set(figures['digests']) == {'scenario paper-case1', 'scenario rig-100hz',
                                       'scenario swing-up', 'ident compare'}
    assert figures['identical'], done.stdout
