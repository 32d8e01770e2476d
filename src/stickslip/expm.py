"""Matrix exponentials of a stack of small dense matrices in one go.

A batch of motors that share their topology needs one augmented exponential per case and step
length (:func:`stickslip.compile.discretise_stack`); ``scipy.linalg.expm`` takes them one call
at a time (≈ 30-80 µs each for a 15 × 15 matrix, most of it call overhead). Here the whole
stack goes through one compiled loop of the scaling-and-squaring method with the degree-13 Padé
approximant (Higham 2005, "The scaling and squaring method for the matrix exponential
revisited", Algorithm 2.3) after a diagonal balancing in powers of 2 (exact): each matrix is
scaled by 2^-s so that its balanced 1-norm is at most θ13, the approximant is evaluated and
solved, and the result squared s times (its own s). Unbalanced, the augmented matrices of a
motor asked for ten squarings and their small input blocks lost four digits against
``scipy.linalg.expm``; balanced they agree to rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .errors import ConfigError

# Padé(13) coefficients b0..b13 and the largest 1-norm it takes unscaled (Higham 2005, Table 2.3).
_PADE13 = np.array([64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                    1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
                    33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0])
THETA_13 = 5.371920351148152


@njit(cache=True, nogil=True)
def _balance(A, scale):
    """Diagonal similarity D⁻¹·A·D in place, D = ``scale`` in powers of 2 (exact), that brings
    each row's and column's off-diagonal 1-norms together (Parlett & Reinsch 1969, LAPACK
    dgebal without permutations). The augmented matrices mix positions and velocities with
    input columns of very different sizes: unbalanced, their 1-norm asks for ten squarings
    where the balanced one asks for none, and each squaring loses accuracy in the small
    blocks (the input responses)."""
    N = A.shape[0]
    scale[:] = 1.0
    changed = True
    sweeps = 0
    while changed and sweeps < 100:
        changed = False
        sweeps += 1
        for i in range(N):
            c = 0.0
            r = 0.0
            for j in range(N):
                if j != i:
                    c += abs(A[j, i])
                    r += abs(A[i, j])
            if c == 0.0 or r == 0.0:
                continue
            total = c + r
            f = 1.0
            g = r / 2.0
            while c < g:
                f *= 2.0
                c *= 4.0
            g = r * 2.0
            while c >= g:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * total:
                changed = True
                scale[i] *= f
                for j in range(N):
                    A[i, j] /= f
                    A[j, i] *= f


@njit(cache=True, nogil=True)
def _expm_each(stack, b, theta, out):
    N = stack.shape[1]
    eye = np.eye(N)
    scale = np.ones(N)
    for k in range(stack.shape[0]):
        A = stack[k].copy()
        _balance(A, scale)
        norm = 0.0
        for j in range(N):
            column = 0.0
            for i in range(N):
                column += abs(A[i, j])
            norm = max(norm, column)
        squarings = 0
        if norm > theta:
            squarings = int(np.ceil(np.log2(norm / theta)))
            A *= 2.0 ** -squarings
        A2 = A @ A
        A4 = A2 @ A2
        A6 = A2 @ A4
        U = A @ (A6 @ (b[13] * A6 + b[11] * A4 + b[9] * A2)
                 + b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * eye)
        V = A6 @ (b[12] * A6 + b[10] * A4 + b[8] * A2) + b[6] * A6 + b[4] * A4 + b[2] * A2 \
            + b[0] * eye
        R = np.ascontiguousarray(np.linalg.solve(V - U, V + U))
        for _ in range(squarings):
            R = R @ R
        for i in range(N):  # exp(A) = D·exp(D⁻¹·A·D)·D⁻¹
            for j in range(N):
                out[k, i, j] = R[i, j] * scale[i] / scale[j]


def expm_stack(matrices: np.ndarray) -> np.ndarray:
    """exp(A) of each square matrix of ``matrices`` (..., N, N), same shape back."""
    A = np.asarray(matrices, dtype=float)
    if A.ndim < 2 or A.shape[-1] != A.shape[-2]:
        raise ConfigError(f"expm_stack: expected (..., N, N) matrices, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ConfigError("expm_stack: the matrices hold non-finite values")
    stack = np.ascontiguousarray(A.reshape(-1, A.shape[-1], A.shape[-1]))
    out = np.empty_like(stack)
    _expm_each(stack, _PADE13, THETA_13, out)
    return out.reshape(A.shape)
