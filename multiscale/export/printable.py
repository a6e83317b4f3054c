"""Printable solids of the ring and its disks, and the files a slicer reads.

The solids are built with gmsh's OpenCASCADE kernel from the same :class:`Ring`
the DEM and FEM use:

- ``walls``: the wall footprint of :mod:`multiscale.export.hinges` (thick walls
  with a filleted flexure neck at both ends of every wall) extruded to the
  ring's height, one solid; expected volume ``footprint area x height``;
- ``arc_i``: when the ring does not fit the bed, the ring cut into arcs of whole
  cells (:func:`multiscale.export.layout.split_into_arcs`). At each cut the hub
  zones of the two nodes of the radial wall are a lap joint: the arc that ends
  there keeps their bottom half and a pin of diameter ``t/2`` and length
  ``0.4 h`` rising from each node; the next arc keeps the top half with a blind
  socket ``2 x 0.1 mm`` wider and ``0.45 h`` deep. By the ring's mirror symmetry
  the exchange of half zones keeps the volume: an arc of c cells has
  ``c/n V_walls + 2 V_pin - 2 V_socket``;
- ``disk`` (or ``disk_<d>mm``): a cylinder of the packing's diameter minus the
  clearance, height h; expected volume ``pi r^2 h``.

Every per-part file (STL, STEP) is written as the part would be printed: turned
to the orientation of smallest bounding box that fits the bed
(:func:`~multiscale.export.layout.fit_on_bed`), centred on the bed, standing on
z = 0, so that a slicer opening the file as written can slice it. A part that
fits no turn (the whole ring on a small bed) is turned to its smallest box and
centred all the same (:attr:`WrittenFile.fits_bed` is False). The layout chooses
the 3MF files: ``assembled`` puts the parts back in the ring's frame for viewing
(the arcs fit together, a disk in every cell at its jammed position); ``plate``
writes the beds (plates) with every copy to print.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import gmsh
import numpy as np

from multiscale.errors import GeometryError, ParameterError
from multiscale.export import _occ
from multiscale.export.check import check_mesh
from multiscale.export.disks import DiskFill
from multiscale.export.files import MeshPart, write_3mf, write_stl
from multiscale.export.hinges import HingeLayout
from multiscale.export.layout import (
    Bed,
    Fit,
    arc_outline,
    fit_on_bed,
    pack_plates,
    smallest_box,
    split_into_arcs,
    walls_outline,
)
from multiscale.geometry import Ring

logger = logging.getLogger(__name__)

__all__ = ["FORMATS", "LAYOUTS", "ExportResult", "PrintedPart", "WrittenFile", "JointSpec",
           "export_printable"]

FORMATS = ("stl", "3mf", "step")
LAYOUTS = ("assembled", "plate")


@dataclass(frozen=True)
class JointSpec:
    """The pin and socket of the lap joint between two arcs, mm."""

    pin_diameter: float
    pin_length: float
    socket_diameter: float
    socket_depth: float

    @classmethod
    def of(cls, ring: Ring, pin_clearance_mm: float = 0.1) -> JointSpec:
        pin = ring.wall_thickness / 2.0
        return cls(pin, 0.4 * ring.height, pin + 2.0 * pin_clearance_mm, 0.45 * ring.height)

    @property
    def pin_volume(self) -> float:
        return math.pi * self.pin_diameter**2 / 4.0 * self.pin_length

    @property
    def socket_volume(self) -> float:
        return math.pi * self.socket_diameter**2 / 4.0 * self.socket_depth


@dataclass(frozen=True, eq=False)
class PrintedPart:
    """A part as printed: its mesh (placed on the bed), volumes and copies.

    ``placement`` (4, 4) is the rigid motion from the ring's frame (or, for a disk,
    from its centre) to the bed; ``fit`` is None when the part fits no turn on the bed.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    occ_volume_mm3: float
    expected_volume_mm3: float
    placement: np.ndarray
    copies: int = 1
    fit: Fit | None = None


@dataclass(frozen=True)
class WrittenFile:
    """One file written: what it holds, its volume (mm3) and bounding box (mm)."""

    path: Path
    part: str
    volume_mm3: float
    bbox_min: tuple[float, float, float]
    bbox_max: tuple[float, float, float]
    objects: int = 1
    fits_bed: bool = True

    @property
    def size(self) -> tuple[float, float, float]:
        return tuple(b - a for a, b in zip(self.bbox_min, self.bbox_max, strict=True))


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_printable` did.

    ``placements[part]`` (4, 4) is the rigid motion from the ring's frame (a disk: from
    its centre) to the bed, as the part's STL and STEP files are written.
    """

    files: list[WrittenFile]
    layout: str
    bed: Bed
    ring_fits_bed: bool
    arcs: list[tuple[int, int]] = field(default_factory=list)
    seconds: float = 0.0
    placements: dict[str, np.ndarray] = field(default_factory=dict)

    def messages(self) -> list[str]:
        """Sentences for the user about the bed."""
        if self.ring_fits_bed:
            return [f"the ring fits the bed {self.bed}"]
        counts = ", ".join(str(c) for _, c in self.arcs)
        return [f"the ring does not fit the bed {self.bed}: the walls' files are centred on it "
                f"but larger; also written as {len(self.arcs)} arcs of {counts} cells, joined "
                "by lap joints with pins, each placed on the bed"]


# ------------------------------------------------------------------- solids
def _walls(hinges: HingeLayout) -> int:
    face = _occ.footprint_face(hinges)
    return _occ.single_volume(_occ.extruded(face, 0.0, hinges.ring.height))


def _disk(diameter: float, height: float) -> int:
    return _occ.single_volume([_occ.cylinder(0.0, 0.0, 0.0, height, diameter / 2.0)])


def _boundary_nodes(ring: Ring, cell: int) -> tuple[int, int]:
    """Inner and outer node of the radial wall at the start of ``cell``."""
    return ring.inner_node(cell), ring.outer_node(ring.outer_segments * cell)


def _arc(hinges: HingeLayout, first: int, count: int, joint: JointSpec) -> int:
    occ, ring = gmsh.model.occ, hinges.ring
    n, h, w = ring.n_cells, ring.height, hinges.half_width
    cells = [(first + k) % n for k in range(-1, count + 1)]
    bonds = sorted({b for k in cells for b in ring.cell_bonds[k]})
    start, end = first % n, (first + count) % n

    def zones(cell):
        return [(2, occ.addDisk(*ring.nodes[node], 0.0, hinges.zone_radii[node],
                                hinges.zone_radii[node])) for node in _boundary_nodes(ring, cell)]

    def strip(cell):
        b = ring.radial_bond(cell)
        p, q = ring.nodes[ring.bonds[b]]
        tag = occ.addRectangle(0.0, -1.04 * w, 0.0, float(ring.bond_lengths[b]), 2.08 * w)
        _occ.place([(2, tag)], p, math.atan2(q[1] - p[1], q[0] - p[0]))
        return [(2, tag)]

    big = 1.25 * ring.outer_radius
    a0, a1 = 2.0 * math.pi * first / n, 2.0 * math.pi * (first + count) / n
    steps = max(2, math.ceil((a1 - a0) / (math.pi / 8.0)))
    angles = np.linspace(a0, a1, steps + 1)
    sector = [(2, _occ.polygon_face(np.vstack([[0.0, 0.0], big * np.stack(
        [np.cos(angles), np.sin(angles)], axis=1)])))]
    region, _ = occ.fuse(sector, strip(start))
    region, _ = occ.cut(region, strip(end) + zones(start) + zones(end))

    footprint = _occ.footprint_face(hinges, bonds)
    full, _ = occ.intersect(occ.copy(footprint), region)
    lower, _ = occ.intersect(occ.copy(footprint), zones(end))
    upper, _ = occ.intersect(footprint, zones(start))
    solids = (_occ.extruded(full, 0.0, h) + _occ.extruded(lower, 0.0, h / 2.0)
              + _occ.extruded(upper, h / 2.0, h / 2.0))
    solids += [_occ.cylinder(*ring.nodes[node], h / 2.0, joint.pin_length,
                             joint.pin_diameter / 2.0) for node in _boundary_nodes(ring, end)]
    body, _ = occ.fuse(solids[:1], solids[1:])
    sockets = [_occ.cylinder(*ring.nodes[node], h / 2.0, joint.socket_depth,
                             joint.socket_diameter / 2.0) for node in _boundary_nodes(ring, start)]
    body, _ = occ.cut(body, sockets)
    return _occ.single_volume(body)


def _placed(volume: int, placement: np.ndarray) -> None:
    """Apply a rigid (4, 4) transform (a turn about z and a shift) to an OCC solid."""
    angle = math.atan2(placement[1, 0], placement[0, 0])
    dims = [(3, volume)]
    if angle:
        gmsh.model.occ.rotate(dims, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, angle)
    gmsh.model.occ.translate(dims, *placement[:3, 3])
    gmsh.model.occ.synchronize()


# ------------------------------------------------------------------ export
def _build(name: str, builder: Callable[[], int], expected: float, out: Path,
           formats: Sequence[str], placement: np.ndarray, copies: int,
           fit: Fit | None, written: list[WrittenFile]) -> PrintedPart:
    started = time.perf_counter()
    fits = fit is not None
    with _occ.occ_model(name):
        volume = builder()
        occ_volume = _occ.volume_of(volume)
        _placed(volume, placement)
        if "step" in formats:
            path = out / f"{name}.step"
            _occ.write_step(path)
            box = gmsh.model.occ.getBoundingBox(3, volume)
            written.append(WrittenFile(path, name, occ_volume, tuple(box[:3]), tuple(box[3:]),
                                       fits_bed=fits))
        vertices, faces = _occ.surface_mesh(volume)
    check = check_mesh(vertices, faces, expected)
    problems = check.problems()
    if problems:
        raise GeometryError(f"the mesh of part {name!r} is not printable: {'; '.join(problems)}")
    if "stl" in formats:
        path = write_stl(out / f"{name}.stl", vertices, faces, name)
        written.append(WrittenFile(path, name, check.volume_mm3, check.bbox_min, check.bbox_max,
                                   fits_bed=fits))
    logger.info("part %s: %d triangles, volume %.6g mm3 (expected %.6g, OCC %.6g) in %.1f s",
                name, len(faces), check.volume_mm3, expected, occ_volume,
                time.perf_counter() - started)
    return PrintedPart(name, vertices, faces, occ_volume, expected, placement, copies, fit)


def _write_3mf(path: Path, parts: list[tuple[PrintedPart, list[np.ndarray]]], label: str,
               written: list[WrittenFile]) -> None:
    mesh_parts = [MeshPart(p.name, p.vertices, p.faces, tuple(placements))
                  for p, placements in parts]
    write_3mf(path, mesh_parts)
    corners, volume = [], 0.0
    for part, placements in parts:
        for placement in placements:
            moved = part.vertices @ placement[:3, :3].T + placement[:3, 3]
            corners += [moved.min(axis=0), moved.max(axis=0)]
        volume += len(placements) * check_mesh(part.vertices, part.faces).volume_mm3
    corners = np.array(corners)
    written.append(WrittenFile(path, label, volume, tuple(corners.min(axis=0).tolist()),
                               tuple(corners.max(axis=0).tolist()),
                               objects=sum(len(p) for _, p in parts)))


def _shift(x: float, y: float) -> np.ndarray:
    out = np.eye(4)
    out[:2, 3] = x, y
    return out


def _on_bed(points: np.ndarray, bed: Bed) -> tuple[Fit | None, np.ndarray]:
    """The fit of an outline on ``bed`` (None if none) and the placement that prints it:
    turned to its smallest box that fits (or its smallest box), centred on the bed."""
    fit = fit_on_bed(points, bed)
    return fit, (fit or smallest_box(points)).placement(bed)


def export_printable(ring: Ring, out_dir: str | Path, disks: DiskFill | None = None, *,
                     formats: Sequence[str] = FORMATS, layout: str = "assembled",
                     bed: Bed | None = None) -> ExportResult:
    """Build the printable parts of ``ring`` (and its disks) and write them to ``out_dir``.

    Parameters
    ----------
    ring : Ring
    out_dir : path
        Created if missing; files are named after their parts (``walls.stl``, ...).
    disks : DiskFill, optional
        The disks of every cell; without them only the walls are written.
    formats : sequence of {"stl", "3mf", "step"}
    layout : {"assembled", "plate"}
        Which 3MF files: the ring assembled (for viewing) or the plates to print. The
        STL and STEP files are placed on the bed in both.
    bed : Bed
        Default: the Prusa i3 MK3S, 250 x 210 mm.

    The hinges are the ring's (:attr:`multiscale.geometry.Ring.hinge`).

    Raises
    ------
    ParameterError
        for an unknown format or layout, or a bed smaller than one cell.
    GeometryError
        if the hinges do not fit the walls, or a disk does not fit its cell.
    """
    started = time.perf_counter()
    formats = tuple(dict.fromkeys(f.strip().lower() for f in formats))
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise ParameterError(f"unknown format(s) {', '.join(map(repr, unknown)) or 'none'}; "
                             f"choose from {', '.join(FORMATS)}")
    if layout not in LAYOUTS:
        raise ParameterError(f"unknown layout {layout!r}; choose assembled or plate")
    bed = Bed() if bed is None else bed
    hinges = HingeLayout(ring)
    fits, walls_placement = _on_bed(walls_outline(hinges), bed)
    arcs = [] if fits is not None else split_into_arcs(hinges, bed)
    disk_sizes = {}
    if disks is not None:
        for name, d in zip(disks.part_names(), disks.printed_diameters_mm, strict=True):
            disk_sizes.setdefault(name, []).append(d)
    if fits is None:
        logger.info("the ring does not fit the bed %s: splitting it into %d arcs",
                    bed, len(arcs))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[WrittenFile] = []
    plate = layout == "plate"
    joint = JointSpec.of(ring)

    walls = _build("walls", lambda: _walls(hinges), hinges.wall_volume, out, formats,
                   walls_placement, 1, fits, written)
    arc_parts = []
    for k, (first, count) in enumerate(arcs):
        fit, placement = _on_bed(arc_outline(hinges, first, count), bed)
        expected = (count / ring.n_cells * hinges.wall_volume
                    + 2.0 * (joint.pin_volume - joint.socket_volume))
        arc_parts.append(_build(
            f"arc_{k + 1}", lambda first=first, count=count: _arc(hinges, first, count, joint),
            expected, out, formats, placement, 1, fit, written))
    disk_parts = []
    for name, ds in disk_sizes.items():
        d = float(np.mean(ds))
        disk_parts.append(_build(
            name, lambda d=d: _disk(d, ring.height), math.pi * d * d / 4.0 * ring.height, out,
            formats, _shift(bed.width_mm / 2.0, bed.depth_mm / 2.0), len(ds) * ring.n_cells,
            Fit(0.0, (d, d), (0.0, 0.0)) if d <= min(bed.usable) else None, written))

    if "3mf" in formats:
        names = disks.part_names() if disks is not None else []
        centres = disks.centres_in_ring(ring) if disks is not None else np.zeros((0, 0, 2))
        # back from the bed to the ring's frame
        disk_placements = [(p, [_shift(*centres[c, j]) @ np.linalg.inv(p.placement)
                                for c in range(ring.n_cells)
                                for j in range(len(names)) if names[j] == p.name])
                           for p in disk_parts]
        if not plate:
            _write_3mf(out / "assembled.3mf",
                       [(walls, [np.linalg.inv(walls.placement)]), *disk_placements],
                       "assembled", written)
            if arc_parts:
                _write_3mf(out / "assembled_arcs.3mf",
                           [*((a, [np.linalg.inv(a.placement)]) for a in arc_parts),
                            *disk_placements], "assembled arcs", written)
        else:
            _write_plates(out, [walls] if fits else arc_parts, disk_parts, bed, written)
    placements = {p.name: p.placement for p in [walls, *arc_parts, *disk_parts]}
    return ExportResult(written, layout, bed, fits is not None, arcs,
                        time.perf_counter() - started, placements)


def _write_plates(out: Path, big: list[PrintedPart], small: list[PrintedPart], bed: Bed,
                  written: list[WrittenFile]) -> None:
    """Shelf-pack every copy of every part onto beds; one 3MF per bed (``plate_<k>.3mf``)."""
    items = [(part, copy) for part in [*big, *small] for copy in range(part.copies)]
    plates = pack_plates([item[0].fit.size for item in items], bed)
    centre = np.array([bed.width_mm / 2.0, bed.depth_mm / 2.0])
    for k, plate in enumerate(plates):
        placements: dict[str, tuple[PrintedPart, list[np.ndarray]]] = {}
        for i, x, y in plate:
            part = items[i][0]
            placements.setdefault(part.name, (part, []))[1].append(_shift(*(np.array([x, y])
                                                                            - centre)))
        _write_3mf(out / f"plate_{k + 1}.3mf", list(placements.values()), f"plate {k + 1}",
                   written)
