"""``multiscale export`` writes the files and prints each with its volume and box."""

import json

from multiscale.cli import main


def test_export_prints_each_file_with_volume_and_box(tmp_path, capsys):
    cfg = tmp_path / "ring.toml"
    cfg.write_text("n_cells = 4\n")
    out = tmp_path / "out"
    assert main(["export", "--config", str(cfg), "--disk-diameter", "40", "--formats", "stl",
                 "--bed", "320x320", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "fits the bed 320 x 320 mm" in text
    assert sorted(p.name for p in out.iterdir()) == ["disk.stl", "walls.stl"]
    for name in ("walls.stl", "disk.stl"):
        line = next(line for line in text.splitlines() if name in line)
        assert "volume" in line and "mm3" in line and "box" in line


def test_export_json(tmp_path, capsys):
    cfg = tmp_path / "ring.toml"
    cfg.write_text("n_cells = 4\n")
    assert main(["export", "--config", str(cfg), "--formats", "step", "--bed", "320x320",
                 "--json", "--out", str(tmp_path / "o")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ring_fits_bed"] and [f["part"] for f in data["files"]] == ["walls"]
    assert data["files"][0]["volume_mm3"] > 0
