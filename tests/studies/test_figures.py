"""The figures package: no backend chosen at import, the gallery's legend and 'N more'."""

import subprocess
import sys
from pathlib import Path

import multiscale.figures.packings as packings_figure
from multiscale.dem.packing import read_packings

ROOT = Path(__file__).parents[2]
N6 = ROOT / "multiscale" / "data" / "packings" / "N6" / "packings.json"


def test_importing_the_figures_keeps_the_users_backend():
    code = ("import matplotlib; matplotlib.use('svg'); "
            "import multiscale.figures.packings, multiscale.figures.study, "
            "multiscale.studies.report; print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert out.stdout.strip() == "svg"


def _drawn(monkeypatch, packings, **kwargs):
    figures = []

    def keep(fig, path, dpi=130):
        figures.append(fig)
        return Path(path)

    monkeypatch.setattr(packings_figure, "save_png", keep)
    packings_figure.gallery(packings, "gallery.png", **kwargs)
    return figures[0]


def test_the_gallery_says_how_many_it_leaves_out(monkeypatch):
    packings = read_packings(N6)
    fig = _drawn(monkeypatch, packings, title="6 disks", max_panels=20)
    hidden = len(packings) - 20
    assert hidden > 0
    assert fig._suptitle.get_text() == f"6 disks (the 20 densest shown, {hidden} more not drawn)"
    assert sum(ax.has_data() for ax in fig.axes) == 20
    full = _drawn(monkeypatch, packings, title="6 disks")
    assert full._suptitle.get_text() == "6 disks"


def test_the_gallery_legend_names_every_colour(monkeypatch):
    fig = _drawn(monkeypatch, read_packings(N6)[:3])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["disk of the force network", "rattler (held by fewer than 3 contacts)",
                      "contact", "densest packing"]
