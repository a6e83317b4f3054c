"""One cell with its disks (multiscale.fem.cell): the model's geometry, loads and input
checks, and the 7-disk packing's pressure ramp (coarse mesh, two steps): converged,
balanced, independent of the disks' rotation constraint and of the penalty, written."""

import numpy as np
import pytest

from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.errors import GeometryError, ParameterError
from multiscale.fem._mirror import reflect
from multiscale.fem.cell import CellSetup, build_cell, pressure_ramp, shear_ramp, symmetric_disk
from multiscale.fem.solver import Model, NewtonOptions, Part, solve
from multiscale.geometry import Ring

COARSE = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}


def _packing(name):
    packing = read_packings(shipped_packings()[name])[0]
    return packing.positions_mm, 2.0 * packing.radii_mm


@pytest.fixture(scope="module")
def seven(tmp_path_factory):
    centres, diameters = _packing("N7")
    return build_cell(CellSetup(centres, diameters, **COARSE),
                      mesh_dir=tmp_path_factory.mktemp("cell7"))


@pytest.fixture(scope="module")
def centred(tmp_path_factory):
    centre, diameter = symmetric_disk(clearance_mm=0.2)
    return build_cell(CellSetup([centre], [diameter], symmetric=True, **COARSE),
                      mesh_dir=tmp_path_factory.mktemp("cell1"))


PRESSURES = [0.01, 0.02]


@pytest.fixture(scope="module")
def seven_ramp(seven):
    return pressure_ramp(seven, PRESSURES)


def _answer(curve):
    return np.concatenate([curve.inward_displacement_mm, curve.area_strain,
                           np.array(list(curve.contact_forces_n.values())).ravel()])


def test_seven_disk_ramp_converges_and_its_forces_balance(seven, seven_ramp):
    curve = seven_ramp
    assert np.all(curve.newton_iterations >= 1)
    # the held hubs' reactions balance the pressure's resultant on the free nodes (the
    # part on the hubs' own nodes goes straight to the supports)
    model = seven.model
    held = np.concatenate([seven.hubs[i] for i in seven.corner_hubs])
    free = np.setdiff1d(np.arange(model.mesh.nvertices), held)
    unit = seven.pressure_forces(1.0)
    resultant = np.array([unit[model.nodal_dofs[c, free]].sum() for c in (0, 1)])
    for pressure, reaction in zip(PRESSURES, curve.hub_reaction_n, strict=True):
        np.testing.assert_allclose(reaction, -pressure * resultant,
                                   atol=1e-5 * pressure * np.linalg.norm(resultant))
    # the disks carry load, every contact pushes, and the cell shrinks with P
    forces = np.array(list(curve.contact_forces_n.values()))
    assert np.all(forces >= 0.0) and forces[:, -1].max() > 0.1
    assert 0.0 < curve.area_strain[0] < curve.area_strain[1]
    assert 0.0 < curve.inward_displacement_mm[0] < curve.inward_displacement_mm[1]


def test_each_contact_acts_equally_on_both_bodies(seven, seven_ramp):
    # Newton's third law per contact pair at the last step: the penalty forces on the
    # slave nodes and on the master edges' nodes sum to zero
    model = seven.model
    u = np.zeros(model.n_dofs)
    u[model.nodal_dofs.T] = seven_ramp.fields.displacement[-1]
    for contact in model.contacts:
        forces = -contact.evaluate(u).residual()
        slave = [forces[model.nodal_dofs[c, contact.nodes]].sum() for c in (0, 1)]
        master = [forces[model.nodal_dofs[c, np.unique(contact.master)]].sum() for c in (0, 1)]
        np.testing.assert_allclose(np.add(slave, master), 0.0,
                                   atol=1e-12 * (1.0 + np.linalg.norm(slave)))


def test_the_rotation_constraint_does_not_change_the_answer(tmp_path, seven_ramp):
    centres, diameters = _packing("N7")
    stiff = build_cell(CellSetup(centres, diameters, rotation_stiffness=100.0, **COARSE),
                       mesh_dir=tmp_path)
    other = _answer(pressure_ramp(stiff, PRESSURES, keep_fields=False))
    reference = _answer(seven_ramp)
    np.testing.assert_allclose(other, reference, rtol=1e-4, atol=1e-6 * reference.max())


def test_doubling_the_penalty_changes_the_answer_by_less_than_a_percent(tmp_path, seven_ramp):
    # in CI since the condensed method: the coarse 7-disk ramp takes 2-4 s
    centres, diameters = _packing("N7")
    stiff = build_cell(CellSetup(centres, diameters, penalty=400.0, **COARSE),
                       mesh_dir=tmp_path)
    other = pressure_ramp(stiff, PRESSURES, keep_fields=False)
    np.testing.assert_allclose(other.inward_displacement_mm, seven_ramp.inward_displacement_mm,
                               rtol=0.01)
    np.testing.assert_allclose(other.area_strain, seven_ramp.area_strain, rtol=0.01)
    big = np.array(list(seven_ramp.contact_forces_n.values()))
    np.testing.assert_allclose(np.array(list(other.contact_forces_n.values())), big,
                               atol=0.01 * big.max())


def test_a_converged_ramp_writes_fields_that_read_back(tmp_path, seven_ramp):
    import meshio

    from multiscale.fem.cell import write_cell
    files = write_cell(seven_ramp, tmp_path)
    assert files[0].read_text().count("\n") == len(PRESSURES) + 1
    pieces = sorted(tmp_path.glob("*.vtu"))
    assert len(pieces) == len(PRESSURES)
    mesh = meshio.read(pieces[-1])
    assert mesh.points.shape[0] == len(seven_ramp.fields.points)
    np.testing.assert_allclose(mesh.point_data["displacement_mm"][:, :2],
                               seven_ramp.fields.displacement[-1], rtol=1e-6, atol=1e-12)
    assert np.abs(mesh.point_data["displacement_mm"]).max() > 0.0


def test_symmetric_mesh_is_its_own_mirror_image(centred):
    point, direction = centred.setup.axis
    points = centred.model.points
    image = reflect(points, point, direction)
    nearest = np.linalg.norm(image[:, None, :2] - points[None, :, :2], axis=2).min(axis=1) \
        if len(points) < 3000 else None
    if nearest is None:  # a k-d tree for the larger meshes
        from scipy.spatial import cKDTree
        nearest = cKDTree(points).query(image)[0]
    assert nearest.max() < 1e-9
    # the mirror maps the groups onto themselves: same area on both sides of the axis
    mesh = centred.fem_mesh.mesh
    for name in ("walls", "disk_0"):
        elements = mesh.subdomains[name]
        centroid = mesh.p[:, mesh.t[:, elements]].mean(axis=1).T
        side = (centroid - point) @ np.array([-direction[1], direction[0]])
        assert abs(np.count_nonzero(side > 0) - np.count_nonzero(side < 0)) == 0


def test_outer_face_is_the_outer_wall_and_the_pressure_pushes_along_the_axis(seven):
    ring = seven.setup.ring
    loop = seven.setup.loop
    chain = np.linalg.norm(np.diff(loop[1:-1], axis=0), axis=1).sum()
    # the face runs from hub to hub along the outer chords, plus the notches' detours
    # (6 notches on the outer face, each at most twice its depth longer than its chord)
    depth = ring.hinge.depth(ring.wall_thickness)
    assert chain - 2 * ring.hub_radii[0] < seven.face_length_mm < chain + 6 * 2 * depth
    force = seven.pressure_forces(0.01).reshape(-1)
    total = np.array([force[seven.model.nodal_dofs[c]].sum() for c in (0, 1)])
    # its resultant points inward along the symmetry axis, P h times the face's chord
    _, axis = seven.setup.axis
    assert total @ axis < 0.0
    assert abs(total @ seven.setup.tangent) < 1e-6 * np.linalg.norm(total)
    span = np.linalg.norm(loop[-2] - loop[1])
    assert np.linalg.norm(total) == pytest.approx(0.01 * ring.height * span, rel=0.05)


def test_cavity_is_the_free_region_less_the_notches(seven):
    ring = seven.setup.ring
    # the walls' inner faces enclose the free region, the notches (one per wall end on
    # the inner face) added, the hubs' fillets at the corners removed
    notches = 2 * len(seven.hubs) * ring.hinge.notch_area(ring.wall_thickness)
    assert seven.cavity_area() == pytest.approx(ring.cell.free_area + notches, rel=0.01)


def test_every_hub_holds_nodes_and_contacts_pair_touching_disks(seven):
    assert all(len(hub) >= 3 for hub in seven.hubs)
    pairs = {pair for pair in seven.contacts if pair[1] >= 0}
    packing = read_packings(shipped_packings()["N7"])[0]
    touching = {tuple(sorted(map(int, p))) for p in packing.to_dict()["contacts"][
        "particle_particle"]}
    assert touching <= pairs
    at_walls = {int(j) for j, _ in packing.to_dict()["contacts"]["particle_wall"]}
    assert at_walls <= {j for j, k in seven.contacts if k < 0}


def test_regularisation_does_not_change_a_converged_answer(tmp_path):
    """The tangent-only stabilisation: a supported body gives the same answer with it."""
    from multiscale.fem import meshing
    fem_mesh = meshing.wall_segment(mesh_dir=tmp_path)
    answers = []
    for alpha in (0.0, 1e-9, 1e-7):
        model = Model(fem_mesh, [Part("wall", CellSetup.__dataclass_fields__["wall"]
                                      .default_factory())], 10.0)
        if alpha:
            model.set_regularisation(np.arange(model.n_dofs), alpha * 3500.0 * 10.0)
        clamp, end = fem_mesh.nodes("end_left"), fem_mesh.nodes("end_right")
        fixed = np.concatenate([model.node_dofs(clamp), model.node_dofs(end)])
        values = np.concatenate([np.zeros(2 * len(clamp)),
                                 np.tile([0.01, 0.0], len(end))])
        rest = np.zeros(model.n_dofs)
        step = solve(model, [1.0], fixed, lambda _, v=values: v, lambda _, f=rest: f,
                     NewtonOptions(rtol=1e-9, max_iterations=60))[0]
        answers.append(step.reactions[model.nodal_dofs[0, end]].sum())
    assert answers[1] == pytest.approx(answers[0], rel=1e-8)
    assert answers[2] == pytest.approx(answers[0], rel=1e-8)


@pytest.mark.parametrize("solver", ["superlu-mmd", "superlu-colamd", "superlu-mmd-ata"])
def test_linear_solvers_agree(tmp_path, solver):
    from multiscale.fem.experiments import wall_pull
    reference = wall_pull(mesh_dir=tmp_path)
    other = wall_pull(mesh_dir=tmp_path, options=NewtonOptions(linear_solver=solver))
    assert other.stiffness == pytest.approx(reference.stiffness, rel=1e-9)


def test_no_disks_raises():
    with pytest.raises(ParameterError, match="at least one disk"):
        CellSetup(np.zeros((0, 2)), [])


def test_a_disk_that_does_not_fit_raises():
    centre, diameter = symmetric_disk()
    with pytest.raises(GeometryError, match=r"does not fit.*largest disk that fits"):
        CellSetup([centre], [diameter + 1.0])
    with pytest.raises(GeometryError, match="does not fit"):
        CellSetup([[0.0, 0.0]], [10.0])


def test_overlapping_disks_raise():
    centres, diameters = _packing("N7")
    centres = centres.copy()
    centres[1] = centres[0] + 0.9 * (centres[1] - centres[0])
    with pytest.raises(GeometryError, match="disks 0 and 1 overlap"):
        CellSetup(centres, diameters)


def test_nan_raises():
    centres, diameters = _packing("N6")
    bad = centres.copy()
    bad[2, 0] = np.nan
    with pytest.raises(ParameterError, match="finite"):
        CellSetup(bad, diameters)
    with pytest.raises(ParameterError, match="penalty"):
        CellSetup(centres, diameters, penalty=float("nan"))


def test_bad_loads_raise(centred):
    with pytest.raises(ParameterError, match=r"must be >= 0 MPa.*give pressures >= 0"):
        pressure_ramp(centred, [0.01, -0.02])
    with pytest.raises(ParameterError, match="finite"):
        pressure_ramp(centred, [0.01, float("nan")])
    with pytest.raises(ParameterError, match="finite"):
        shear_ramp(centred, [0.1, float("inf")])
    with pytest.raises(ParameterError, match="pressure_mpa must be >= 0"):
        shear_ramp(centred, [0.1], pressure_mpa=-1.0)


def test_asymmetric_disks_refuse_a_mirrored_mesh():
    centres, diameters = _packing("N7")
    with pytest.raises(GeometryError, match="no mirror image"):
        build_cell(CellSetup(centres, diameters, symmetric=True, **COARSE))


def test_a_ring_cell_of_other_walls_is_used(tmp_path):
    ring = Ring(wall_thickness=2.5)
    centre, diameter = symmetric_disk(ring, clearance_mm=1.0)
    setup = CellSetup([centre], [diameter], ring=ring, **COARSE)
    assert setup.loop.shape == (ring.outer_segments + 3, 2)
