# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Linear algebra in a fixed order of operations: the same bits with every BLAS kernel.

numpy's matrix products (`@`, `np.dot`), `np.convolve` and `np.linalg` call BLAS and LAPACK,
whose kernels OpenBLAS picks for the CPU at run time (or as `OPENBLAS_CORETYPE` says). The
kernels add in different orders, in blocks of different widths, with or without fused
multiply-adds, so their results differ in the last digits from one kernel to another; a
closed loop, an outlier-pruned fit or a catch decided by a threshold can amplify those
digits into another run. Every result of this project computed from such an operation goes
through the functions here instead:

- loops whose order of operations is written below (sums run in ascending index order with
  one accumulator);
- every product rounded before it is added: numba compiles without fast-math, and LLVM
  contracts a multiply and an add into an FMA only under it, so the compiled kernels give
  the bits that interpreted Python gives, on any CPU numba targets.

Arrays are float64; the algorithms are the textbook ones for the project's sizes (a few to
a few dozen rows and columns, or regressors of thousands of rows): Gaussian elimination
with partial pivoting, cyclic Jacobi for symmetric eigenproblems, Householder QR for least
squares.
"""

from __future__ import annotations

import math

import numpy as np

from rip_core.errors import RipCoreError
from rip_core.jit import njit

JACOBI_SWEEPS = 60        # cyclic Jacobi sweeps at most (quadratic convergence: ~10 needed)
RANK_TOLERANCE = np.finfo(np.float64).eps   # of lstsq's R, per row or column (as LAPACK's)


class SingularMatrixError(RipCoreError, np.linalg.LinAlgError):
    """A singular matrix to solve with or invert, or a rank-deficient least squares problem."""


class ConvergenceError(RipCoreError, np.linalg.LinAlgError):
    """An iteration (the Jacobi sweeps) did not converge, or its matrix is not finite."""


def _matrix(x) -> np.ndarray:
    return np.array(x, dtype=np.float64, order='C')


@njit
def _matmul_kernel(a, b):
    n, m = a.shape
    p = b.shape[1]
    out = np.empty((n, p))
    for i in range(n):
        for j in range(p):
            s = 0.0
            for k in range(m):
                s += a[i, k] * b[k, j]
            out[i, j] = s
    return out


def matmul(a, b) -> np.ndarray:
    """
    Return `a @ b`, with numpy's shape rules for these cases.

    A 1-D operand is a row on the left and a column on the right, and its axis is dropped
    from the result; an `a` of more than two dimensions is a stack of matrices, each
    multiplied by the 1-D or 2-D `b`.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.ndim < 1 or b.ndim not in (1, 2):
        raise ValueError(f'matmul takes an a of 1-D or more and a 1-D or 2-D b, got {a.ndim}-D '
                         f'and {b.ndim}-D')
    a2 = np.ascontiguousarray(a.reshape(1, -1) if a.ndim == 1 else a.reshape(-1, a.shape[-1]))
    b2 = np.ascontiguousarray(b.reshape(-1, 1) if b.ndim == 1 else b)
    if a2.shape[1] != b2.shape[0]:
        raise ValueError(f'matmul: shapes {a.shape} and {b.shape} do not align')
    out = _matmul_kernel(a2, b2)
    if a.ndim == 1:
        return out[0, 0] if b.ndim == 1 else out[0]
    lead = a.shape[:-1]
    return out.reshape(lead) if b.ndim == 1 else out.reshape(lead + (b2.shape[1],))


@njit(inline=True)
def _back_substitute(r, b, n):
    """Overwrite b's first n rows with r^-1 b, r's upper triangle of n x n the matrix."""
    for c in range(n - 1, -1, -1):
        for j in range(b.shape[1]):
            s = b[c, j]
            for k in range(c + 1, n):
                s -= r[c, k] * b[k, j]
            b[c, j] = s / r[c, c]


@njit
def _solve_kernel(a, b):
    """Overwrite b with a^-1 b (a overwritten by its LU factors); False if a is singular."""
    n = a.shape[0]
    m = b.shape[1]
    for c in range(n):
        pivot = c
        for r in range(c + 1, n):
            if abs(a[r, c]) > abs(a[pivot, c]):
                pivot = r
        if a[pivot, c] == 0.0:
            return False
        if pivot != c:
            for j in range(n):
                a[c, j], a[pivot, j] = a[pivot, j], a[c, j]
            for j in range(m):
                b[c, j], b[pivot, j] = b[pivot, j], b[c, j]
        for r in range(c + 1, n):
            f = a[r, c] / a[c, c]
            for j in range(c + 1, n):
                a[r, j] -= f * a[c, j]
            for j in range(m):
                b[r, j] -= f * b[c, j]
    _back_substitute(a, b, n)
    return True


def solve(a, b) -> np.ndarray:
    """
    Return x of a x = b (a square; b a vector or a matrix of right-hand sides).

    Raises SingularMatrixError where the elimination meets a zero pivot.
    """
    a, b = _matrix(a), _matrix(b)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f'solve needs a square matrix, got shape {a.shape}')
    rhs = b.reshape(-1, 1) if b.ndim == 1 else b
    if rhs.ndim != 2 or rhs.shape[0] != a.shape[0]:
        raise ValueError(f'solve: right-hand side of shape {b.shape} for a {a.shape} matrix')
    rhs = np.ascontiguousarray(rhs)
    if not _solve_kernel(a, rhs):
        raise SingularMatrixError('singular matrix')
    return rhs[:, 0] if b.ndim == 1 else rhs


def inv(a) -> np.ndarray:
    """Return a^-1 (raises SingularMatrixError for a singular a)."""
    a = _matrix(a)
    return solve(a, np.eye(a.shape[0]))


@njit
def _jacobi_kernel(a, v, sweeps):
    """Diagonalise the symmetric a in place (v accumulates the rotations); True if converged."""
    n = a.shape[0]
    for _ in range(sweeps):
        off = 0.0
        scale = 0.0
        for i in range(n):
            scale += a[i, i] * a[i, i]
            for j in range(i + 1, n):
                off += a[i, j] * a[i, j]
        if off == 0.0 or off <= 1e-32 * scale:
            return True
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + np.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):
                    akp = a[k, p]
                    akq = a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(n):
                    apk = a[p, k]
                    aqk = a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(n):
                    vkp = v[k, p]
                    vkq = v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    return False


def eigh(a) -> tuple[np.ndarray, np.ndarray]:
    """
    Return (w, v) of a symmetric matrix: eigenvalues ascending, v[:, i] the unit eigenvector.

    Cyclic Jacobi; only the symmetric part 0.5 (a + a^T) is used.
    """
    a = _matrix(a)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f'eigh needs a square matrix, got shape {a.shape}')
    if not np.all(np.isfinite(a)):
        raise ConvergenceError('eigh of a matrix with non-finite entries')
    # scaled by its largest entry (a power of two: exact), so that the sums of squares of
    # the convergence test neither overflow nor underflow
    scale = math.ldexp(1.0, math.frexp(float(np.max(np.abs(a))))[1]) if np.any(a) else 1.0
    work = 0.5 * (a + a.T) / scale
    v = np.eye(a.shape[0])
    if not _jacobi_kernel(work, v, JACOBI_SWEEPS):
        raise ConvergenceError(f'the Jacobi iteration did not converge in {JACOBI_SWEEPS} '
                               'sweeps')
    w = np.diag(work) * scale
    order = np.argsort(w, kind='stable')
    return w[order], np.ascontiguousarray(v[:, order])


def eigvalsh(a) -> np.ndarray:
    """Return the eigenvalues of a symmetric matrix, ascending."""
    return eigh(a)[0]


@njit(inline=True)
def _reflect(a, c, vv, target, j):
    """Apply H = I - 2 v v^T / vv, v = a[c:, c], to rows c: of column j of target."""
    s = 0.0
    for r in range(c, a.shape[0]):
        s += a[r, c] * target[r, j]
    f = 2.0 * s / vv
    for r in range(c, a.shape[0]):
        target[r, j] -= f * a[r, c]


@njit
def _lstsq_kernel(a, b):
    """
    Overwrite b's first n rows with x of min |a x - b| (Householder QR of a, m x n, m >= n).

    False where R has a diagonal entry at most RANK_TOLERANCE * max(m, n) times its largest
    (rank deficient to working precision).
    """
    m, n = a.shape
    k_rhs = b.shape[1]
    for c in range(n):
        norm = 0.0
        for r in range(c, m):
            norm += a[r, c] * a[r, c]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return False
        alpha = -norm if a[c, c] >= 0.0 else norm
        a[c, c] -= alpha        # v = a[c:, c] - alpha e1, H = I - 2 v v^T / v^T v
        vv = 0.0
        for r in range(c, m):
            vv += a[r, c] * a[r, c]
        for j in range(c + 1, n):
            _reflect(a, c, vv, a, j)
        for j in range(k_rhs):
            _reflect(a, c, vv, b, j)
        a[c, c] = alpha         # R's diagonal; above it R, below it the reflector's tail
    largest = 0.0
    for c in range(n):
        largest = max(largest, abs(a[c, c]))
    for c in range(n):
        if abs(a[c, c]) <= RANK_TOLERANCE * max(m, n) * largest:
            return False
    _back_substitute(a, b, n)
    return True


def lstsq(a, b) -> np.ndarray:
    """
    Return x minimising |a x - b| (Householder QR).

    `a` has at least as many rows as columns. SingularMatrixError where it is rank deficient
    to working precision (a diagonal entry of R at most RANK_TOLERANCE * max(m, n) times the
    largest): where numpy's lstsq returns the least-norm solution, this refuses.
    """
    a, b = _matrix(a), _matrix(b)
    if a.ndim != 2 or a.shape[0] < a.shape[1]:
        raise ValueError(f'lstsq needs a tall or square matrix, got shape {a.shape}')
    rhs = np.ascontiguousarray(b.reshape(-1, 1) if b.ndim == 1 else b)
    if rhs.shape[0] != a.shape[0]:
        raise ValueError(f'lstsq: right-hand side of shape {b.shape} for a {a.shape} matrix')
    a = np.ascontiguousarray(a)
    if not _lstsq_kernel(a, rhs):
        raise SingularMatrixError('rank-deficient least-squares problem')
    x = rhs[:a.shape[1]]
    return x[:, 0] if b.ndim == 1 else np.ascontiguousarray(x)


def polyfit(x, y, degree: int) -> np.ndarray:
    """
    Return the least-squares polynomial's coefficients, highest power first.

    The order of np.polyfit and np.polyval; the Vandermonde columns are scaled to unit norm.
    """
    x = np.asarray(x, dtype=np.float64)
    vander = np.ones((len(x), degree + 1))
    for column in range(degree - 1, -1, -1):   # x^k by repeated products (no pow ufunc)
        vander[:, column] = vander[:, column + 1] * x
    scale = np.sqrt(np.sum(vander * vander, axis=0))
    scale[scale == 0.0] = 1.0
    return lstsq(vander / scale, y) / scale


@njit
def _convolve_full_kernel(a, v):
    # out[i] = sum of a[k] v[i - k] over k ascending, from 0.0: taken one v[j] at a time
    # (j = i - k descending), each output gets the same terms in the same order, and the
    # inner loop runs over outputs independent of each other
    n, m = len(a), len(v)
    out = np.zeros(n + m - 1)
    for j in range(m - 1, -1, -1):
        w = v[j]
        for k in range(n):
            out[k + j] += a[k] * w
    return out


def convolve(a, v, mode: str = 'full') -> np.ndarray:
    """
    Return the discrete linear convolution of two 1-D sequences.

    np.convolve's modes: 'full' (length n + m - 1), 'same' (length max(n, m), centred as
    numpy centres it) and 'valid' (length max(n, m) - min(n, m) + 1).
    """
    if mode not in ('full', 'same', 'valid'):
        raise ValueError(f"convolve mode must be 'full', 'same' or 'valid', got {mode!r}")
    a = _matrix(a)
    v = _matrix(v)
    if a.ndim != 1 or v.ndim != 1 or not len(a) or not len(v):
        raise ValueError('convolve takes two non-empty 1-D sequences')
    full = _convolve_full_kernel(a, v)
    long, short = max(len(a), len(v)), min(len(a), len(v))
    if mode == 'full':
        return full
    if mode == 'same':
        start = (short - 1) // 2
        return full[start:start + long]
    return full[short - 1:long]     # valid
