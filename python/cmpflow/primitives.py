"""The RBF basis and the reconstruction of a path from position-space weights, in numpy.

The same formulas as the C++ library (plugins/primitives/src/basis.cpp; docs/primitives.md,
"Phase and basis"; Paraschos et al. 2013, section 3), in the same order of operations, so that
``reconstruct`` gives what the ``primitives.Reconstruct`` node gives to rounding (the tests hold it
to 1e-9 m against the node's output):

    c_k = k / (K - 1),   sigma = width / (K - 1)
    b_k(s) = exp(-(s - c_k)^2 / (2 sigma^2)),   phi_k(s) = b_k(s) / sum_j b_j(s)
    dphi_k/ds = phi_k(s) (beta_k(s) - sum_j phi_j(s) beta_j(s)),   beta_k(s) = -(s - c_k) / sigma^2
    tau(s) = Phi(s)^T w

A weight vector is dimension-major (``w[d * K + k]``), a stacked trajectory time-major
(``y[t * D + d]``). The exponents are shifted by their maximum before ``exp`` (the normalisation
cancels the shift), so narrow kernels cannot underflow.
"""

import math
from collections import namedtuple

import numpy as np

__all__ = ["RbfBasis", "Trajectory", "uniform_phase", "reconstruct", "min_jerk"]

#: A path at phase samples: ``phase`` (T,), ``positions`` (T, D) or (N, T, D) for a batch of
#: weight vectors, ``times`` (T,) or None (as the C++ Trajectory, whose times may be empty).
Trajectory = namedtuple("Trajectory", ["phase", "positions", "times"])


def min_jerk(s):
    """The minimum-jerk time law m(s) = 10 s^3 - 15 s^4 + 6 s^5 (basis.hpp's ``min_jerk``)."""
    s = np.asarray(s, dtype=np.float64)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def uniform_phase(samples):
    """Phase samples 0, 1/(T-1), ..., 1 (``RbfBasis::uniform_phase``: fewer than 2 samples give
    zeros)."""
    samples = int(samples)
    if samples < 2:
        return np.zeros(max(samples, 0))
    return np.linspace(0.0, 1.0, samples)


class RbfBasis:
    """Normalised Gaussian RBFs: ``kernels`` centres evenly spaced on [0, 1], both ends included,
    width parameter ``width`` (sigma = width / (kernels - 1)), repeated over ``dims`` dimensions."""

    def __init__(self, kernels, width, dims=1):
        if isinstance(kernels, float) and kernels.is_integer():
            kernels = int(kernels)
        if isinstance(dims, float) and dims.is_integer():
            dims = int(dims)
        if not isinstance(kernels, (int, np.integer)) or kernels < 2:
            raise ValueError("RBF basis needs at least 2 kernels, got %r" % (kernels,))
        width = float(width)
        if not (width > 0.0) or not math.isfinite(width):
            raise ValueError("RBF width must be positive and finite, got %r" % (width,))
        if not isinstance(dims, (int, np.integer)) or dims < 1:
            raise ValueError("RBF basis needs dims >= 1, got %r" % (dims,))
        self.kernels = int(kernels)
        self.width = width
        self.dims = int(dims)
        self.sigma = width / (self.kernels - 1)
        # c_k = k / (K - 1), computed as the C++ does (a double division per centre).
        self.centres = np.arange(self.kernels, dtype=np.float64) / (self.kernels - 1)

    @property
    def size(self):
        """Entries of a weight vector: kernels x dims."""
        return self.kernels * self.dims

    def __repr__(self):
        return "RbfBasis(kernels=%d, width=%r, dims=%d)" % (self.kernels, self.width, self.dims)

    @staticmethod
    def _phase(phase):
        p = np.asarray(phase, dtype=np.float64)
        if p.ndim != 1:
            raise ValueError("phase must be a 1-D array of samples, got shape %s" % (p.shape,))
        if not np.all(np.isfinite(p)):
            raise ValueError("phase has a non-finite sample at index %d"
                             % int(np.flatnonzero(~np.isfinite(p))[0]))
        return p

    def values(self, phase):
        """One dimension's basis at each phase sample: T x K (row t is phi(s_t))."""
        p = self._phase(phase)
        inv = 1.0 / (2.0 * self.sigma * self.sigma)
        d = p[:, None] - self.centres[None, :]
        e = -d * d * inv
        e = np.exp(e - e.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)

    def derivatives(self, phase):
        """d phi / ds at each phase sample: T x K."""
        p = self._phase(phase)
        phi = self.values(p)
        inv_var = 1.0 / (self.sigma * self.sigma)
        beta = -(p[:, None] - self.centres[None, :]) * inv_var
        mean_beta = (phi * beta).sum(axis=1, keepdims=True)
        return phi * (beta - mean_beta)

    def block(self, phase):
        """The block-diagonal basis for all dims, stacked time-major: (T D) x (K D); row t D + d
        holds phi(s_t) in the columns of dimension d. Maps a weight vector to a stacked path."""
        phi = self.values(phase)
        t_count = phi.shape[0]
        out = np.zeros((t_count * self.dims, self.size))
        for d in range(self.dims):
            out[d::self.dims, d * self.kernels:(d + 1) * self.kernels] = phi
        return out

    def _weight_matrix(self, w):
        w = np.asarray(w, dtype=np.float64)
        if w.ndim not in (1, 2) or w.shape[-1] != self.size:
            raise ValueError(
                "weights have shape %s, the basis expects %d kernels x %d dims = %d entries per "
                "vector (a vector of %d, or N x %d)"
                % (w.shape, self.kernels, self.dims, self.size, self.size, self.size))
        # Dimension-major w[d K + k] -> (..., K, D): column d holds dimension d's kernels.
        return w.reshape(w.shape[:-1] + (self.dims, self.kernels)).swapaxes(-1, -2)

    def evaluate(self, w, phase):
        """tau(s) = Phi(s)^T w at each sample: T x D for one weight vector, N x T x D for N x W."""
        return self.values(phase) @ self._weight_matrix(w)

    def evaluate_derivative(self, w, phase):
        """d tau / ds at each sample: T x D (or N x T x D)."""
        return self.derivatives(phase) @ self._weight_matrix(w)


def _basis_of(weights, kernels, width, dims):
    """The basis of ``weights``: a cmpflow.datasets.Weights carries its own; a plain array needs
    kernels (and width, dims)."""
    space = getattr(weights, "space", None)
    if space is not None:
        if space != "position":
            raise ValueError(
                "weights are in %s space: they encode a forcing term, not a path; integrate them "
                "with a start and a goal (primitives.Integrate) instead of reconstructing"
                % space)
        return weights.basis(), weights.values
    if kernels is None:
        raise ValueError("reconstruct: plain weight arrays need kernels= (and width=, dims=): "
                         "the basis is not stored in the array")
    return RbfBasis(kernels, width, dims), weights


def reconstruct(weights, samples=100, duration=0.0, kernels=None, width=1.5, dims=3):
    """The path of position-space weights at ``samples`` evenly spaced phases, as the
    ``primitives.Reconstruct`` node computes it (its params ``samples`` and ``duration``: when
    duration > 0, times = phase * duration, else None).

    ``weights`` is a ``cmpflow.datasets.Weights`` (its basis and space are used; force-space
    weights are refused, as the node refuses them) or an array of one vector (W,) or a batch
    (N, W) with ``kernels``, ``width``, ``dims`` given. Returns a ``Trajectory``.
    """
    basis, w = _basis_of(weights, kernels, width, dims)
    samples = int(samples)
    if samples < 2:
        raise ValueError("reconstruct: samples must be at least 2, got %d" % samples)
    duration = float(duration)
    if not (duration >= 0.0) or not math.isfinite(duration):
        raise ValueError("reconstruct: duration must be >= 0 and finite, got %r" % duration)
    phase = uniform_phase(samples)
    positions = basis.evaluate(w, phase)
    times = phase * duration if duration > 0.0 else None
    return Trajectory(phase, positions, times)
