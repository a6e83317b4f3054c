"""The ablation table: one ingredient switched at a time, resumed, any number of workers."""

import json

import pytest

from multiscale.studies.ablation import VARIANTS, markdown_table, run_ablation

# a small table: one pressure, a 4-step cord ramp to 0.02 MPa, shear to 0.3 mm
SMALL = {"pressures_mpa": (0.01,), "max_pressure_mpa": 0.02, "bulk_steps": 4,
         "shear_steps": 4, "max_displacement_mm": 0.3}
PICK = [v for v in VARIANTS if v.name in ("reference (as built)", "no substrate drag")]


def test_the_sheet_carries_the_small_strain_shear_and_the_table_resumes(tmp_path):
    """Without the sheet's drag the ring's small-strain G falls by more than 10 times (the
    frictionless ring turns on its hinges; the reference ablation says 30 times) and B by
    less than 2 (the walls' hoop); a rerun with one worker reads the table back
    unchanged."""
    table = run_ablation(tmp_path, PICK, workers=2, **SMALL)
    ref, free = table["reference (as built)"][0], table["no substrate drag"][0]
    assert ref["G_over_E"] > 10 * free["G_over_E"] > 0.0
    assert 0.5 < free["B_over_E"] / ref["B_over_E"] < 2.0
    files = sorted(tmp_path.glob("*.json"))
    assert len(files) == 2
    stamps = [f.stat().st_mtime_ns for f in files]
    again = run_ablation(tmp_path, PICK, workers=1, **SMALL)
    assert again == json.loads(json.dumps(table))
    assert [f.stat().st_mtime_ns for f in files] == stamps
    text = markdown_table(table)
    assert text.count("\n") == 4 and "no substrate drag" in text


def test_the_sliding_rings_hand_estimate_is_its_drag_over_the_arms():
    """(2/pi) mu_s W for the 7-particle ring: mu_s W is the paper's 1 N, so 2/pi N; none
    without the sheet's drag."""
    import math
    from dataclasses import replace

    from multiscale.ring import Friction, RingModel
    from multiscale.studies.analysis import sheet_plateau_n

    model = RingModel.build(fill="studies/packings/N7/packings.json:0", friction=Friction())
    assert sheet_plateau_n(model) == pytest.approx(2.0 / math.pi, rel=0.01)
    # the walls alone: their printed 0.56 N of the ring's 1.89 N
    walls = sheet_plateau_n(model, disks=False)
    assert walls == pytest.approx(2.0 / math.pi * 0.53 * 0.558, rel=0.01)
    assert walls < sheet_plateau_n(model)
    assert sheet_plateau_n(RingModel.build(fill="empty")) is None
    dry = RingModel.build(fill="empty", friction=replace(Friction(), substrate_mu=0.0))
    assert sheet_plateau_n(dry) is None
