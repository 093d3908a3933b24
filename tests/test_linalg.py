# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_core.linalg and rip_core.libm: correct against what can be derived (residuals,
reconstructions, numpy to rounding), and compiled to exactly the bits of the same code run
as Python: no reordering or fused multiply-add that would depend on the CPU numba compiles
for (libm's own results are the C library's)."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from rip_core import libm, linalg

RNG = np.random.default_rng(7)
A = RNG.normal(size=(6, 6))
B = RNG.normal(size=(6, 3))
TALL = RNG.normal(size=(40, 4))


def test_matmul_follows_numpys_shapes():
    v, stack = RNG.normal(size=6), RNG.normal(size=(5, 2, 6))
    for x, y in ((A, B), (v, A), (A, v), (v, v), (stack, v), (stack, B)):
        assert np.allclose(linalg.matmul(x, y), x @ y, rtol=1e-13, atol=1e-14)
        assert np.shape(linalg.matmul(x, y)) == np.shape(x @ y)
    with pytest.raises(ValueError, match='do not align'):
        linalg.matmul(A, TALL)


def test_solve_and_inverse_leave_residuals_at_rounding():
    x = linalg.solve(A, B)
    assert np.max(np.abs(A @ x - B)) < 1e-12
    assert np.max(np.abs(linalg.inv(A) @ A - np.eye(6))) < 1e-12
    assert linalg.solve(A, B[:, 0]).shape == (6,)


def test_a_singular_matrix_is_reported():
    with pytest.raises(linalg.SingularMatrixError, match='singular'):
        linalg.solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.ones(2))
    with pytest.raises(np.linalg.LinAlgError):     # what callers of numpy's solve catch
        linalg.inv(np.zeros((3, 3)))


def test_eigh_reconstructs_the_matrix_with_orthonormal_vectors():
    s = A @ A.T + np.diag(np.arange(6.0))
    w, v = linalg.eigh(s)
    assert np.all(np.diff(w) >= 0.0)
    assert np.max(np.abs(v.T @ v - np.eye(6))) < 1e-13
    assert np.max(np.abs(v @ np.diag(w) @ v.T - s)) < 1e-12 * np.max(np.abs(s))
    assert np.allclose(w, np.linalg.eigvalsh(s), rtol=1e-12)
    assert np.array_equal(linalg.eigvalsh(np.diag([3.0, 1.0, 2.0])), [1.0, 2.0, 3.0])


def test_lstsq_meets_the_normal_equations_and_polyfit_recovers_a_polynomial():
    b = RNG.normal(size=40)
    x = linalg.lstsq(TALL, b)
    assert np.max(np.abs(TALL.T @ (TALL @ x - b))) < 1e-12
    t = np.linspace(0.0, 2.0, 25)
    assert np.allclose(linalg.polyfit(t, 1.0 - 2.0 * t + 0.5 * t * t, 2), [0.5, -2.0, 1.0],
                       rtol=1e-12)
    with pytest.raises(linalg.SingularMatrixError, match='rank'):
        linalg.lstsq(np.zeros((5, 2)), np.ones(5))


@pytest.mark.parametrize('mode', ['full', 'same', 'valid'])
@pytest.mark.parametrize('n, m', [(9, 3), (9, 4), (3, 9), (5, 5), (1, 1)])
def test_convolve_matches_numpys_modes(mode, n, m):
    a, v = RNG.normal(size=n), RNG.normal(size=m)
    assert np.allclose(linalg.convolve(a, v, mode), np.convolve(a, v, mode), rtol=1e-13,
                       atol=1e-15)


def test_libm_maps_are_the_scalar_functions():
    x = np.linspace(-7.0, 7.0, 1001).reshape(7, 143)
    for mapped, scalar in ((libm.sin, math.sin), (libm.cos, math.cos), (libm.tanh, math.tanh),
                           (libm.logistic, lambda u: 1.0 / (1.0 + math.exp(-u)))):
        out = mapped(x)
        assert out.shape == x.shape
        assert [float(y) for y in out.ravel()] == [scalar(float(u)) for u in x.ravel()]


PROBE = """
import sys
import numpy as np
from rip_core import libm, linalg
rng = np.random.default_rng(11)
a, b, tall = rng.normal(size=(12, 12)), rng.normal(size=(12, 3)), rng.normal(size=(60, 5))
x = rng.normal(size=400)
out = [linalg.matmul(rng.normal(size=(30, 50)), rng.normal(size=(50, 20))),
       linalg.solve(a, b), linalg.inv(a), *linalg.eigh(a @ a.T + np.eye(12)),
       linalg.lstsq(tall, rng.normal(size=60)), linalg.polyfit(x, 3.0 * x - x * x, 2),
       linalg.convolve(x, rng.normal(size=31), 'same'),
       libm.sin(x), libm.cos(x), libm.tanh(x), libm.logistic(x)]
sys.stdout.write(' '.join(float(v).hex() for o in out for v in np.ravel(o)))
"""


def probe(**env) -> str:
    done = subprocess.run([sys.executable, '-c', PROBE], env={**os.environ, **env},
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def test_compiled_kernels_give_the_bits_of_the_same_code_run_as_python():
    """No reassociation, no fused multiply-add: the order written is the order run."""
    compiled = probe()
    assert compiled == probe(NUMBA_DISABLE_JIT='1')
    assert len(compiled.split()) == 30 * 20 + 12 * 3 + 144 + 12 + 144 + 5 + 3 + 400 + 4 * 400


def test_a_numerically_rank_deficient_problem_is_refused_not_solved():
    x = RNG.normal(size=30)
    collinear = np.column_stack([x, 3.0 * x / 7.0 * 7.0 / 3.0, np.ones(30)])
    with pytest.raises(linalg.SingularMatrixError, match='rank'):
        linalg.lstsq(collinear, RNG.normal(size=30))
    with pytest.raises(linalg.SingularMatrixError):
        linalg.polyfit(np.full(10, 2.0), RNG.normal(size=10), 1)


def test_eigh_of_tiny_huge_and_non_finite_matrices():
    assert np.allclose(linalg.eigvalsh([[0.0, 1e-170], [1e-170, 0.0]]), [-1e-170, 1e-170],
                       rtol=1e-12, atol=0.0)
    assert np.allclose(linalg.eigvalsh([[1e160, 1e160], [1e160, 1e160]]), [0.0, 2e160],
                       rtol=1e-12, atol=1e145)
    with pytest.raises(linalg.ConvergenceError, match='non-finite'):
        linalg.eigh([[1.0, np.nan], [np.nan, 1.0]])


def test_numbers_keep_their_shape():
    assert libm.sin(0.5).shape == () and float(libm.sin(0.5)) == math.sin(0.5)
    assert linalg.solve(A.T, B).flags.c_contiguous     # a transposed input is copied to C
