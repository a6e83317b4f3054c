import numpy as np
import pytest

from multiscale.dem import Walls


def random_system(seed: int, n_disks: int = 6, thickness: float = 0.5):
    """Disks scattered in a box of wall segments (some overlapping), random radii."""
    rng = np.random.default_rng(seed)
    nodes = np.array([[0.0, 0.0], [6.0, -0.5], [7.0, 5.0], [3.0, 7.5], [-0.5, 5.0]])
    nodes += rng.normal(0.0, 0.2, nodes.shape)
    segments = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 0]])
    walls = Walls(nodes, segments, thickness)
    positions = rng.uniform([0.5, 0.5], [6.0, 6.5], (n_disks, 2))
    radii = rng.uniform(0.8, 1.6, n_disks)
    return positions, radii, walls


@pytest.fixture
def system():
    return random_system
