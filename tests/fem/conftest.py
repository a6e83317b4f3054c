"""Shared fixtures of the FEM tests: meshes come from meshes/ (reference meshes
committed, others cached), so most tests do not run gmsh."""

from pathlib import Path

import numpy as np
import pytest
from skfem import MeshTri

from multiscale.fem.meshing import FemMesh

ROOT = Path(__file__).resolve().parents[2]
MESH_DIR = ROOT / "meshes"


@pytest.fixture(scope="session")
def mesh_dir():
    return MESH_DIR


def annulus_quarter(inner, outer, n_radial, n_angular=None) -> FemMesh:
    """Structured mesh of the quarter annulus (no gmsh), nodes exactly on the circles.

    Boundaries: ``inner``, ``outer``, ``sym_y`` (theta = 0: u_y = 0),
    ``sym_x`` (theta = pi/2: u_x = 0); subdomain ``body``.
    """
    n_angular = n_angular or int(np.ceil(n_radial * np.pi / 2 * (inner + outer) / 2
                                         / (outer - inner)))
    mesh = MeshTri.init_tensor(np.linspace(inner, outer, n_radial + 1),
                               np.linspace(0.0, np.pi / 2, n_angular + 1))
    r, t = mesh.p
    mesh = MeshTri(np.array([r * np.cos(t), r * np.sin(t)]), mesh.t)
    tol = 1e-9
    sag = 0.25 * (outer - inner) / n_radial  # facet midpoints lie inside the circles
    mesh = mesh.with_boundaries({
        "inner": lambda x: np.abs(np.hypot(x[0], x[1]) - inner) < sag,
        "outer": lambda x: np.abs(np.hypot(x[0], x[1]) - outer) < sag,
        "sym_y": lambda x: np.abs(x[1]) < tol,
        "sym_x": lambda x: np.abs(x[0]) < tol,
    }).with_subdomains({"body": lambda x: np.ones(x.shape[1], dtype=bool)})
    return FemMesh(mesh, "annulus_quarter", {"inner": inner, "outer": outer, "n": n_radial})
