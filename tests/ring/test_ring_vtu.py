"""Ring states as VTU files and ramps as PVD time series: what ParaView would show."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from multiscale.errors import ConfigError, ParameterError
from multiscale.geometry import Ring
from multiscale.io.vtu import (
    CELL_KINDS,
    POINT_KINDS,
    read_ramp_pvd,
    read_state_vtu,
    write_ramp_pvd,
    write_state_vtu,
)
from multiscale.ring import PART_NAMES, Load, bulk_loads, kernel_load, quasi_static

from .conftest import build_ideal


@pytest.fixture(scope="module")
def ramp_and_model():
    model = build_ideal(Ring(), "disk:45")
    return quasi_static(model, bulk_loads(0.02, 2, unload=True)), model


def test_wall_forces_are_the_bond_forces_and_hold_the_bond_energy(ramp_and_model, tmp_path):
    """The ``force`` of the walls: k (L - L0), tension positive. Their energies F^2 / 2k add
    up to the compiled kernel's bond energy; under outside pressure the outer wall is in
    compression."""
    ramp, model = ramp_and_model
    top = 2
    x = ramp.states[top]
    vtu = read_state_vtu(write_state_vtu(tmp_path / "top.vtu", model, x, threshold_n=1e-4,
                                         reference=ramp.states[0]))
    forces = vtu["wall_forces"]
    assert np.array_equal(vtu["walls"], model.ring.bonds)
    assert np.allclose(forces, model.bond_forces(x), rtol=1e-15, atol=0)
    k = model.stiffness.bond_stiffness(model.ring.bond_lengths)
    parts = model.energy_and_forces(x, kernel_load(model, Load(pressure_mpa=0.02)))[1]
    assert np.sum(forces**2 / (2 * k)) == pytest.approx(parts[PART_NAMES.index("bond")],
                                                        rel=1e-9)
    outer = [model.ring.outer_bond(j)
             for j in range(model.ring.n_cells * model.ring.outer_segments)]
    assert np.abs(forces).max() > 1.0  # N: no longer the zeros of before
    assert forces[outer].mean() < 0.0
    c = model.contacts(x, threshold_n=1e-4)
    assert np.allclose(np.sort(vtu["contact_forces"]),
                       np.sort(np.concatenate([c["pp_force"], c["pw_force"]])))
    assert np.allclose(vtu["displacement"], x - ramp.states[0], rtol=0, atol=1e-12)


def test_kind_codes_are_named_in_the_field_data(ramp_and_model, tmp_path):
    ramp, model = ramp_and_model
    vtu = read_state_vtu(write_state_vtu(tmp_path / "s.vtu", model, ramp.states[1]))
    fields = vtu["field_data"]
    for name, code in POINT_KINDS.items():
        assert int(fields[f"point_kind_{name}"][0]) == code
    for name, code in CELL_KINDS.items():
        assert int(fields[f"cell_kind_{name}"][0]) == code
    assert len(vtu["disk_centres"]) == model.n_disks
    assert len(vtu["nodes"]) == model.n_nodes
    # the default reference is the model's initial state
    assert np.allclose(vtu["displacement"], ramp.states[1] - model.initial_state(), atol=1e-12)


def _read_steps_with_vtk(files):
    """Every VTU of the collection through VTK's own XML reader (VTK has no PVD reader:
    that one is ParaView's; the collection is the XML parsed here)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    steps = []
    for path in files:
        reader = vtkXMLUnstructuredGridReader()
        reader.SetFileName(str(path))
        reader.Update()
        grid = reader.GetOutput()
        cd, pd, fd = grid.GetCellData(), grid.GetPointData(), grid.GetFieldData()
        steps.append({
            "kind": vtk_to_numpy(cd.GetArray("kind")),
            "force": vtk_to_numpy(cd.GetArray("force")),
            "displacement": vtk_to_numpy(pd.GetArray("displacement")),
            "wall_code": int(vtk_to_numpy(fd.GetArray("cell_kind_wall"))[0]),
            "pressure_mpa": float(vtk_to_numpy(fd.GetArray("pressure_mpa"))[0]),
            "n_points": grid.GetNumberOfPoints()})
    return steps


def _read_steps_with_meshio(files):
    import meshio

    steps = []
    for path in files:
        mesh = meshio.read(path)
        steps.append({
            "kind": np.concatenate(mesh.cell_data["kind"]),
            "force": np.concatenate(mesh.cell_data["force"]),
            "displacement": mesh.point_data["displacement"],
            "wall_code": int(mesh.field_data["cell_kind_wall"][0]),
            "pressure_mpa": float(mesh.field_data["pressure_mpa"][0]),
            "n_points": len(mesh.points)})
    return steps


def test_a_ramp_is_a_pvd_time_series_of_every_step(ramp_and_model, tmp_path):
    ramp, model = ramp_and_model
    pvd = write_ramp_pvd(tmp_path / "out" / "bulk.pvd", model, ramp)
    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection"
    series = read_ramp_pvd(pvd)
    assert [t for t, _ in series] == [float(s.step) for s in ramp.steps]
    assert all(f.parent == tmp_path / "out" / "bulk" for _, f in series)
    try:
        steps = _read_steps_with_vtk([f for _, f in series])
    except ImportError:
        steps = _read_steps_with_meshio([f for _, f in series])
    assert len(steps) == len(ramp.steps) == 5
    n = model.n_nodes + model.n_disks
    for k, (step, record) in enumerate(zip(steps, ramp.steps, strict=True)):
        walls = step["kind"] == step["wall_code"]
        assert walls.sum() == model.ring.n_bonds
        assert step["pressure_mpa"] == record.pressure_mpa
        move = step["displacement"][:n, :2]
        assert np.allclose(move, ramp.states[k] - ramp.states[0], rtol=0, atol=1e-12)
        if record.pressure_mpa > 0:
            assert np.abs(step["force"][walls]).min() > 0.0
            assert np.abs(step["force"][walls]).max() > 1.0
    assert np.all(steps[0]["displacement"] == 0.0)
    # a shorter ramp into the same file leaves no steps of the longer one behind
    short = type(ramp)(ramp.kind, ramp.steps[:2], ramp.states[:2], ramp.model)
    write_ramp_pvd(pvd, model, short)
    assert sorted(p.name for p in (tmp_path / "out" / "bulk").iterdir()) == [
        "bulk_0000.vtu", "bulk_0001.vtu"]


def test_bad_inputs_of_the_writers(ramp_and_model, tmp_path):
    ramp, model = ramp_and_model
    other = build_ideal(Ring(), "empty")
    with pytest.raises(ParameterError, match="a state of this model has shape"):
        write_state_vtu(tmp_path / "x.vtu", other, ramp.states[0])
    with pytest.raises(ParameterError, match="a state of this model has shape"):
        write_ramp_pvd(tmp_path / "x.pvd", other, ramp)
    with pytest.raises(ParameterError, match="ends in .pvd"):
        write_ramp_pvd(tmp_path / "bulk", model, ramp)
    with pytest.raises(ConfigError, match="PVD file .* cannot be read"):
        read_ramp_pvd(tmp_path / "missing.pvd")
