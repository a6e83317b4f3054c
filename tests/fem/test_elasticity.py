"""Elasticity: patch test, convergence against Lame's thick cylinder, neo-Hookean law."""

import numpy as np
import pytest
from skfem import Basis, ElementTriP1, ElementVector, FacetBasis, LinearForm, MeshTri, asm
from skfem.helpers import dot

from multiscale.fem import meshing
from multiscale.fem.elasticity import neo_hookean
from multiscale.fem.hertz import lame_cylinder_displacement
from multiscale.fem.materials import Material
from multiscale.fem.meshing import FemMesh
from multiscale.fem.solver import Model, Part, solve
from tests.fem.conftest import annulus_quarter

PLA_STRESS = Material(3500.0, 0.35, "stress")
PLA_STRAIN = Material(3500.0, 0.35, "strain")


def _irregular_square(seed=0) -> FemMesh:
    mesh = MeshTri.init_sqsymmetric().refined(3)
    rng = np.random.default_rng(seed)
    p = mesh.p.copy()
    interior = np.setdiff1d(np.arange(mesh.nvertices), mesh.boundary_nodes())
    p[:, interior] += rng.uniform(-0.015, 0.015, (2, len(interior)))
    mesh = MeshTri(p * 5.0, mesh.t).with_subdomains({"body": lambda x: x[0] > -1})
    return FemMesh(mesh, "square")


@pytest.mark.parametrize("material", [PLA_STRESS, PLA_STRAIN], ids=["stress", "strain"])
def test_patch_test_reproduces_a_linear_field_exactly(material):
    fem_mesh = _irregular_square()
    model = Model(fem_mesh, [Part("body", material)], thickness_mm=10.0)
    grad = np.array([[1e-3, -4e-4], [2.5e-4, -7e-4]])
    exact = model.points @ grad.T + np.array([0.01, -0.02])
    boundary = fem_mesh.mesh.boundary_nodes()
    fixed = model.node_dofs(boundary)
    values = exact[boundary].ravel()
    (step,) = solve(model, [1.0], fixed, lambda load: values, lambda load: np.zeros(model.n_dofs))
    np.testing.assert_allclose(model.displacement(step.u), exact, atol=1e-13)
    # constant stress: every element has the same von Mises stress
    vm = model.von_mises(step.u)
    assert np.ptp(vm) < 1e-9 * vm.mean()


def _cylinder_errors(n_radial, material, inner=5.0, outer=10.0, pressure=10.0):
    fem_mesh = annulus_quarter(inner, outer, n_radial)
    h = 10.0
    model = Model(fem_mesh, [Part("body", material)], thickness_mm=h)
    mesh = fem_mesh.mesh
    traction = FacetBasis(mesh, ElementVector(ElementTriP1()), facets=mesh.boundaries["inner"])
    load = asm(LinearForm(lambda v, w: dot(-pressure * w.n, v)), traction) * h
    fixed = np.concatenate([model.node_dofs(fem_mesh.nodes("sym_x"), 0),
                            model.node_dofs(fem_mesh.nodes("sym_y"), 1)])
    (step,) = solve(model, [1.0], fixed, lambda s: np.zeros(len(fixed)), lambda s: load)
    basis = Basis(mesh, ElementVector(ElementTriP1()), intorder=4)
    uh = basis.interpolate(step.u)
    x, y = np.asarray(basis.global_coordinates())
    r = np.hypot(x, y)
    ur = lame_cylinder_displacement(r, inner, outer, pressure, material)
    exact = np.array([ur * x / r, ur * y / r])
    l2 = np.sqrt(np.sum(((np.asarray(uh) - exact) ** 2).sum(axis=0) * basis.dx))
    # gradient of u = u_r(r) e_r by finite differences of the closed form in r
    dr = 1e-6
    dur = (lame_cylinder_displacement(r + dr, inner, outer, pressure, material)
           - lame_cylinder_displacement(r - dr, inner, outer, pressure, material)) / (2 * dr)
    er = np.array([x / r, y / r])
    et = np.array([-y / r, x / r])
    grad_exact = (dur * er[:, None] * er[None, :] + (ur / r) * et[:, None] * et[None, :])
    h1 = np.sqrt(np.sum(((np.asarray(uh.grad) - grad_exact) ** 2).sum(axis=(0, 1)) * basis.dx))
    return l2, h1


@pytest.mark.parametrize("material", [PLA_STRESS, PLA_STRAIN], ids=["stress", "strain"])
def test_thick_cylinder_converges_at_the_p1_rates(material):
    levels = [4, 8, 16]
    errors = [_cylinder_errors(n, material) for n in levels]
    l2 = np.array([e[0] for e in errors])
    h1 = np.array([e[1] for e in errors])
    l2_rates = np.log2(l2[:-1] / l2[1:])
    h1_rates = np.log2(h1[:-1] / h1[1:])
    assert np.all(l2_rates > 1.85), l2_rates
    assert np.all(h1_rates > 0.9), h1_rates
    # and the finest mesh is accurate
    ur_exact = lame_cylinder_displacement(5.0, 5.0, 10.0, 10.0, material)
    assert l2[-1] < 5e-3 * ur_exact * np.sqrt(np.pi / 4 * (10**2 - 5**2))


def _nh(material):
    mesh = _irregular_square(1).mesh
    basis = Basis(mesh, ElementVector(ElementTriP1()))
    residual, tangent = neo_hookean(material)
    return basis, residual, tangent


def test_neo_hookean_tangent_is_the_derivative_of_the_residual():
    basis, residual, tangent = _nh(PLA_STRESS)
    rng = np.random.default_rng(2)
    u = 0.01 * rng.standard_normal(basis.N)  # strains of a few per cent
    du = rng.standard_normal(basis.N)
    k = asm(tangent, basis, disp=basis.interpolate(u))
    eps = 1e-6
    r_plus = asm(residual, basis, disp=basis.interpolate(u + eps * du))
    r_minus = asm(residual, basis, disp=basis.interpolate(u - eps * du))
    np.testing.assert_allclose((r_plus - r_minus) / (2 * eps), k @ du, rtol=1e-6,
                               atol=1e-6 * np.abs(k @ du).max())


@pytest.mark.parametrize("material", [PLA_STRESS, PLA_STRAIN], ids=["stress", "strain"])
def test_neo_hookean_linearises_to_the_small_strain_law(material):
    from multiscale.fem.elasticity import linear_elasticity

    basis, _, tangent = _nh(material)
    k_nh = asm(tangent, basis, disp=basis.interpolate(np.zeros(basis.N)))
    k_lin = asm(linear_elasticity(material), basis)
    assert abs(k_nh - k_lin).max() < 1e-9 * abs(k_lin).max()


def test_neo_hookean_is_objective_and_linear_law_is_not():
    basis, residual, _ = _nh(PLA_STRESS)
    x = basis.doflocs  # (2, N): coordinates of each dof
    theta = 0.5
    c, s = np.cos(theta), np.sin(theta)
    px, py = x[0], x[1]
    ux = (c - 1) * px - s * py
    uy = s * px + (c - 1) * py
    u = np.zeros(basis.N)
    u[basis.nodal_dofs[0]] = ux[basis.nodal_dofs[0]]
    u[basis.nodal_dofs[1]] = uy[basis.nodal_dofs[1]]
    r = asm(residual, basis, disp=basis.interpolate(u))
    assert np.abs(r).max() < 1e-9 * PLA_STRESS.youngs_modulus_mpa
    from multiscale.fem.elasticity import linear_elasticity

    k_lin = asm(linear_elasticity(PLA_STRESS), basis)
    assert np.abs(k_lin @ u).max() > 1e-3 * PLA_STRESS.youngs_modulus_mpa


def test_materials_validate_their_input():
    from multiscale import ParameterError

    with pytest.raises(ParameterError, match="0.5"):
        Material(3500.0, 0.5)
    with pytest.raises(ParameterError, match="Young"):
        Material(-1.0, 0.3)
    with pytest.raises(ParameterError, match="finite"):
        Material(float("nan"), 0.3)
    with pytest.raises(ParameterError, match="plane"):
        Material(3500.0, 0.3, "3d")


def test_plane_stress_lambda_is_the_reduced_one():
    m = PLA_STRESS
    e, nu = m.youngs_modulus_mpa, m.poisson_ratio
    # uniaxial stress in the plane: sigma_xx = E eps_xx with eps_yy = -nu eps_xx
    lam, mu = m.lame_lambda_mpa, m.shear_modulus_mpa
    eps_xx, eps_yy = 1.0, -nu
    assert lam * (eps_xx + eps_yy) + 2 * mu * eps_yy == pytest.approx(0.0, abs=1e-9)
    assert lam * (eps_xx + eps_yy) + 2 * mu * eps_xx == pytest.approx(e)
    assert meshing.RECIPE_VERSION >= 1
