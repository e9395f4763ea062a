"""cmpflow.primitives against the C++: the fixture's primitives.Reconstruct node (samples 30,
duration 2 s) reconstructs the dataset's position-space weights; its cached output must equal
cmpflow.primitives.reconstruct of the same weights to 1e-9. Plus the basis' own properties
(partition of unity, derivative by finite differences, block layout) and its errors."""

import unittest

import numpy as np

import fixture
from cmpflow import datasets, primitives

TOLERANCE = 1e-9  # m: the bound between the C++ node and numpy


@fixture.requires_h5py
class MatchesReconstructNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ds = datasets.open(fixture.dataset_path())
        cls.cpp = fixture.cached_trajectories("reconstruct")  # tick order: train, val, test

    def test_every_demonstration(self):
        self.assertEqual(len(self.cpp), sum(fixture.SPLITS.values()))
        first, worst = 0, 0.0
        for name, n in fixture.SPLITS.items():
            w = self.ds[name].weights_position
            py = w.reconstruct(samples=30, duration=2.0)
            self.assertEqual(py.positions.shape, (n, 30, 3))
            for i in range(n):
                phase, positions, times = self.cpp[first + i]
                self.assertEqual(positions.shape, (30, 3))
                np.testing.assert_array_equal(py.phase, phase)
                np.testing.assert_allclose(py.times, times, rtol=0, atol=1e-15)
                err = np.abs(py.positions[i] - positions).max()
                worst = max(worst, err)
                self.assertLess(err, TOLERANCE, "%s demonstration %d" % (name, i))
            first += n
        # Paths of about a metre: the agreement is rounding, not luck of small numbers.
        self.assertGreater(np.abs(self.cpp[0][1]).max(), 0.1)
        print("\nmax |numpy - primitives.Reconstruct| over %d paths: %.3g m" % (first, worst))

    def test_one_vector_and_plain_arrays(self):
        w = self.ds["val"].weights_position
        one = primitives.reconstruct(w.values[1], samples=30, kernels=15, width=1.5, dims=3)
        self.assertEqual(one.positions.shape, (30, 3))
        self.assertIsNone(one.times)
        self.assertLess(np.abs(one.positions - self.cpp[6 + 1][1]).max(), TOLERANCE)
        # The basis with another width is another path.
        other = primitives.reconstruct(w.values[1], samples=30, kernels=15, width=1.0, dims=3)
        self.assertGreater(np.abs(other.positions - self.cpp[7][1]).max(), 1e-4)

    def test_force_weights_are_refused(self):
        with self.assertRaises(ValueError) as cm:
            self.ds["train"].weights_force.reconstruct(samples=30)
        self.assertIn("weights are in force space", str(cm.exception))


class Basis(unittest.TestCase):
    def setUp(self):
        self.basis = primitives.RbfBasis(15, 1.5, 3)
        self.phase = primitives.uniform_phase(101)

    def test_values(self):
        phi = self.basis.values(self.phase)
        self.assertEqual(phi.shape, (101, 15))
        np.testing.assert_allclose(phi.sum(axis=1), 1.0, atol=1e-15)
        self.assertAlmostEqual(self.basis.sigma, 1.5 / 14)
        # The formula, by hand, at one phase: b_k = exp(-(s - c_k)^2 / 2 sigma^2), normalised.
        s, c = self.phase[37], np.arange(15) / 14
        b = np.exp(-(s - c) ** 2 / (2 * self.basis.sigma ** 2))
        np.testing.assert_allclose(phi[37], b / b.sum(), rtol=1e-13)
        # Kernel k peaks at its centre, where the phase samples sit on one (s = k / 14).
        self.assertEqual(np.argmax(primitives.RbfBasis(11, 1.5).values([0.3])[0]), 3)

    def test_narrow_kernels_do_not_underflow(self):
        phi = primitives.RbfBasis(50, 1e-3).values(np.array([0.0, 0.51, 1.0]))
        self.assertTrue(np.all(np.isfinite(phi)))
        np.testing.assert_allclose(phi.sum(axis=1), 1.0)

    def test_derivatives_by_finite_differences(self):
        h = 1e-6
        s = np.linspace(0.05, 0.95, 19)
        numeric = (self.basis.values(s + h) - self.basis.values(s - h)) / (2 * h)
        np.testing.assert_allclose(self.basis.derivatives(s), numeric, atol=1e-6)
        w = np.random.default_rng(1).normal(size=45)
        np.testing.assert_allclose(
            self.basis.evaluate_derivative(w, s),
            (self.basis.evaluate(w, s + h) - self.basis.evaluate(w, s - h)) / (2 * h), atol=1e-5)

    def test_block_is_dimension_major_weights_time_major_paths(self):
        w = np.random.default_rng(2).normal(size=45)
        block = self.basis.block(self.phase)
        self.assertEqual(block.shape, (101 * 3, 45))
        y = block @ w
        np.testing.assert_allclose(y.reshape(101, 3), self.basis.evaluate(w, self.phase),
                                   atol=1e-14)
        # Dimension 1 reads only w[15:30].
        w1 = np.zeros(45)
        w1[15:30] = 1.0
        np.testing.assert_allclose(self.basis.evaluate(w1, self.phase),
                                   np.tile([0.0, 1.0, 0.0], (101, 1)), atol=1e-15)

    def test_uniform_phase(self):
        np.testing.assert_array_equal(primitives.uniform_phase(5), [0, 0.25, 0.5, 0.75, 1])
        np.testing.assert_array_equal(primitives.uniform_phase(1), [0.0])

    def test_errors(self):
        for args, message in (((1, 1.5), "at least 2 kernels, got 1"),
                              ((15, 0.0), "width must be positive and finite, got 0.0"),
                              ((15, 1.5, 0), "dims >= 1, got 0")):
            with self.subTest(args=args), self.assertRaises(ValueError) as cm:
                primitives.RbfBasis(*args)
            self.assertIn(message, str(cm.exception))
        with self.assertRaises(ValueError) as cm:
            self.basis.evaluate(np.zeros(44), self.phase)
        self.assertIn("weights have shape (44,), the basis expects 15 kernels x 3 dims = 45",
                      str(cm.exception))
        with self.assertRaises(ValueError) as cm:
            primitives.reconstruct(np.zeros(45))
        self.assertIn("plain weight arrays need kernels=", str(cm.exception))
        with self.assertRaises(ValueError) as cm:
            primitives.reconstruct(np.zeros(45), samples=1, kernels=15)
        self.assertIn("samples must be at least 2, got 1", str(cm.exception))


if __name__ == "__main__":
    unittest.main()
