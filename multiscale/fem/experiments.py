"""Virtual experiments on the PLA parts (DESIGN.md section 5, issue 4).

Contacts (linear elasticity, frictionless penalty contact, force control by a
rigid plate whose translation is an unknown), each on the smallest symmetric
part of the problem:

- ``disk-plates``: a disk between two rigid plates; the quarter x, y >= 0.
  ``approach`` is the decrease of the distance between the plates.
- ``disk-disk``: two equal disks pressed together by two plates; the halves
  x >= 0. ``approach`` is the decrease of the distance between the centres,
  the overlap of the DEM's disk-disk spring.
- ``disk-wall``: a disk pressed by a plate on a wall segment (2 mm PLA, the
  printed hinge at each end) whose back face rests on a frictionless support;
  the halves x >= 0. ``approach`` is the decrease of the distance from the disk's
  centre to the wall's centre-line, the overlap of the DEM's disk-wall spring.

``half_width`` is that of the elliptic (Hertz) distribution with the same
force and second moment as the FEM pressures,
``a = 2 sqrt(sum p x^2 l / sum p l)`` over the contact nodes (tributary lengths l);
``contact_edge`` is the position of the last node in contact.

Limits of the contact experiments (checked before any work): the forces must stay in
the small-strain range of linear elasticity, and the mesh at the contact must resolve
the Hertz half-width (see :func:`check_contact`).

Structures (geometrically nonlinear where rotations are large), on the walls as
printed (:class:`multiscale.geometry.Hinge`, the outline the export prints):

- :func:`hinge_bend`: one wall end, from the node (clamped: the hub is rigid)
  through the filleted neck to a stub, the stub's end turned rigidly about the
  neck's centre (neo-Hookean); the moment-rotation curve gives k_theta of one hinge.
- :func:`wall_pull`: a wall from node to node with its hinge at each end, one end
  clamped, the other pulled (linear); force over extension is k_s.
"""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from multiscale._validate import finite_number, positive, positive_length
from multiscale.errors import ParameterError
from multiscale.fem import meshing
from multiscale.fem.contact import DEFAULT_PENALTY, NodeToPlate, NodeToSegment
from multiscale.fem.hertz import combined_modulus, hertz_half_width, hertz_peak_pressure
from multiscale.fem.materials import Material
from multiscale.fem.solver import Model, NewtonOptions, Part, Timings, solve
from multiscale.geometry import Hinge, default_hinge

__all__ = [
    "CASES",
    "MAX_PEAK_STRAIN",
    "MIN_ELEMENTS_ACROSS",
    "WARN_PEAK_STRAIN",
    "ContactCurve",
    "ContactSetup",
    "FieldFrames",
    "StructureCurve",
    "check_contact",
    "contact_curve",
    "hinge_bend",
    "wall_pull",
]

log = logging.getLogger(__name__)

#: The contact experiments.
CASES = ("disk-plates", "disk-disk", "disk-wall")
#: Solid printed PLA, plane stress.
PLA = Material()
DEFAULT_OPTIONS = NewtonOptions()
#: Largest peak contact strain p0/E of a force: beyond it linear elasticity with small
#: strains no longer holds (a/R* = 2 p0/E* for a line contact: a few % of the radius).
MAX_PEAK_STRAIN = 0.02
#: Above this peak strain a warning: printed PLA leaves its linear range near 1-2 %.
WARN_PEAK_STRAIN = 0.01
#: Fewest elements across the Hertz half-width at the smallest force: with two the
#: half-width is within 3 % of Hertz's, with one 20 % off (disk between plates, 20 N).
MIN_ELEMENTS_ACROSS = 2.0


@dataclass(frozen=True)
class ContactSetup:
    """Parameters of a contact experiment (mm, MPa).

    ``mesh_size_mm`` is the element size at the contact (default: the Hertz
    half-width at the smallest force over ``grading``); ``far_size_mm`` the
    size away from it (default D / 20); ``penalty`` is beta of
    :mod:`multiscale.fem.contact`.
    """

    case: str = "disk-plates"
    diameter_mm: float = 20.0
    thickness_mm: float = 10.0
    particle: Material = field(default_factory=Material)
    wall: Material = field(default_factory=Material)
    wall_thickness_mm: float = 2.0
    wall_length_mm: float = 20.0
    hinge: Hinge = field(default_factory=default_hinge)
    mesh_size_mm: float | None = None
    far_size_mm: float | None = None
    grading: float = 8.0
    penalty: float = DEFAULT_PENALTY

    def __post_init__(self):
        if self.case not in CASES:
            raise ParameterError(f"case must be one of {', '.join(CASES)}, got {self.case!r}")
        for name in ("diameter_mm", "thickness_mm", "wall_thickness_mm", "wall_length_mm"):
            object.__setattr__(self, name, positive_length(name, getattr(self, name)))
        for name in ("grading", "penalty"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("mesh_size_mm", "far_size_mm"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, positive_length(name, getattr(self, name)))
        if self.particle.plane != self.wall.plane:
            raise ParameterError("particle and wall must use the same plane idealisation, got "
                                 f"{self.particle.plane!r} and {self.wall.plane!r}")

    @property
    def radius_mm(self) -> float:
        return self.diameter_mm / 2.0

    @property
    def hertz_radius_mm(self) -> float:
        """R* of the contact."""
        return self.radius_mm / 2.0 if self.case == "disk-disk" else self.radius_mm

    @property
    def hertz_modulus_mpa(self) -> float:
        """E* of the contact."""
        e = self.particle.effective_modulus_mpa
        if self.case == "disk-plates":
            return e
        if self.case == "disk-disk":
            return combined_modulus(e, e)
        return combined_modulus(e, self.wall.effective_modulus_mpa)

    def hertz_half_width(self, force_n):
        return hertz_half_width(np.asarray(force_n) / self.thickness_mm, self.hertz_radius_mm,
                                self.hertz_modulus_mpa)

    def hertz_peak_pressure(self, force_n):
        return hertz_peak_pressure(np.asarray(force_n) / self.thickness_mm,
                                   self.hertz_radius_mm, self.hertz_modulus_mpa)

    def peak_strain(self, force_n):
        """Peak contact strain of the disk, Hertz's peak pressure over the disk's E
        (plane stress E, plane strain E / (1 - nu^2))."""
        return self.hertz_peak_pressure(force_n) / self.particle.effective_modulus_mpa

    def contact_size(self, smallest_force_n: float) -> float:
        if self.mesh_size_mm is not None:
            return self.mesh_size_mm
        return float(self.hertz_half_width(smallest_force_n)) / self.grading

    def far_size(self) -> float:
        return self.far_size_mm if self.far_size_mm is not None else self.diameter_mm / 20.0


@dataclass(frozen=True, eq=False)
class FieldFrames:
    """Fields for ParaView, one frame per load step, on the modelled part of the domain.

    ``points`` (n, 2), ``triangles`` (m, 3); per frame: ``displacement`` (n, 2) mm,
    ``von_mises`` (m,) MPa, ``contact_pressure`` (n,) MPa.
    """

    points: np.ndarray
    triangles: np.ndarray
    loads: np.ndarray
    displacement: list
    von_mises: list
    contact_pressure: list


@dataclass(frozen=True, eq=False)
class ContactCurve:
    """The force-approach curve of a contact experiment (one row per force)."""

    setup: ContactSetup
    force_n: np.ndarray
    approach_mm: np.ndarray
    half_width_mm: np.ndarray
    contact_edge_mm: np.ndarray
    peak_pressure_mpa: np.ndarray
    newton_iterations: np.ndarray
    n_nodes: int
    contact_size_mm: float
    timings: Timings
    fields: FieldFrames | None = None

    @property
    def hertz_half_width_mm(self) -> np.ndarray:
        return self.setup.hertz_half_width(self.force_n)

    @property
    def hertz_peak_pressure_mpa(self) -> np.ndarray:
        return self.setup.hertz_peak_pressure(self.force_n)

    def rows(self) -> list[dict]:
        """One dict per force: the CLI's JSON objects."""
        a_h, p_h = self.hertz_half_width_mm, self.hertz_peak_pressure_mpa
        return [{"force_N": float(self.force_n[i]), "approach_mm": float(self.approach_mm[i]),
                 "half_width_mm": float(self.half_width_mm[i]),
                 "contact_edge_mm": float(self.contact_edge_mm[i]),
                 "peak_pressure_mpa": float(self.peak_pressure_mpa[i]),
                 "hertz_half_width_mm": float(a_h[i]), "hertz_peak_pressure_mpa": float(p_h[i]),
                 "newton_iterations": int(self.newton_iterations[i])}
                for i in range(len(self.force_n))]


@dataclass(frozen=True, eq=False)
class StructureCurve:
    """Load-displacement curve of a hinge (moment, rotation) or a wall (force, extension)."""

    kind: str
    displacement: np.ndarray
    load: np.ndarray
    stiffness: float
    newton_iterations: np.ndarray
    parameters: dict
    fields: FieldFrames | None = None

    def rows(self) -> list[dict]:
        names = (("rotation_rad", "moment_nmm") if self.kind == "hinge"
                 else ("extension_mm", "force_N"))
        return [{names[0]: float(d), names[1]: float(f), "newton_iterations": int(n)}
                for d, f, n in zip(self.displacement, self.load, self.newton_iterations,
                                   strict=True)]


def _forces(forces_n) -> np.ndarray:
    forces = np.array([finite_number("force", f) for f in np.atleast_1d(forces_n)], dtype=float)
    if forces.size == 0 or np.any(forces <= 0.0):
        raise ParameterError(f"forces must be positive numbers in N, got {forces.tolist()}")
    if np.any(np.diff(forces) <= 0.0):
        raise ParameterError(f"forces must increase, got {forces.tolist()}; sort them")
    return forces


def check_contact(setup: ContactSetup, forces_n) -> None:
    """Refuse forces beyond the small-strain range and meshes too coarse for the contact.

    - the peak contact strain ``p0/E`` of the largest force (Hertz,
      ``p0 = sqrt(P' E*/(pi R*))``, P' = F/h) must not pass :data:`MAX_PEAK_STRAIN` (a
      warning past :data:`WARN_PEAK_STRAIN`): the FEM is linear elasticity with small
      strains, and the half-width grows as a/R* = 2 p0/E*;
    - the element size at the contact must give at least :data:`MIN_ELEMENTS_ACROSS`
      elements across the Hertz half-width of the smallest force.

    Raises
    ------
    ParameterError
        naming the limit, the value and what to use instead.
    """
    forces = _forces(forces_n)
    strain = float(setup.peak_strain(forces[-1]))
    h, r, e = setup.thickness_mm, setup.hertz_radius_mm, setup.hertz_modulus_mpa
    e_disk = setup.particle.effective_modulus_mpa
    if strain > MAX_PEAK_STRAIN:
        largest = h * math.pi * r * (MAX_PEAK_STRAIN * e_disk) ** 2 / e
        raise ParameterError(
            f"a force of {forces[-1]:g} N is beyond the small-strain range of the FEM (linear "
            f"elasticity): its peak contact strain p0/E is {strain:.3g} and its half-width "
            f"{float(setup.hertz_half_width(forces[-1])):.3g} mm is "
            f"{float(setup.hertz_half_width(forces[-1])) / r:.3g} of R* = {r:g} mm (limit: "
            f"strain {MAX_PEAK_STRAIN:g}); use forces up to {largest:.4g} N")
    if strain > WARN_PEAK_STRAIN:
        warnings.warn(f"the force {forces[-1]:g} N gives a peak contact strain p0/E of "
                      f"{strain:.3g}: past {WARN_PEAK_STRAIN:g} printed PLA leaves its linear "
                      "range, the FEM's linear law overestimates the stiffness", stacklevel=2)
    a = float(setup.hertz_half_width(forces[0]))
    size = setup.contact_size(forces[0])
    if a / size < MIN_ELEMENTS_ACROSS:
        raise ParameterError(
            f"a mesh size of {size:g} mm at the contact is too coarse: the Hertz half-width "
            f"at {forces[0]:g} N is {a:.3g} mm, {a / size:.2g} elements across (at least "
            f"{MIN_ELEMENTS_ACROSS:g} needed); use a mesh size <= {a / MIN_ELEMENTS_ACROSS:.3g} "
            f"mm (default: the half-width / {setup.grading:g} = {a / setup.grading:.3g} mm)")


def _mesh(setup: ContactSetup, contact_size: float, mesh_dir):
    common = {"contact_size_mm": contact_size, "grading": setup.grading,
              "size_mm": setup.far_size(), "mesh_dir": mesh_dir}
    if setup.case == "disk-plates":
        return meshing.disk_quarter(setup.diameter_mm, **common)
    if setup.case == "disk-disk":
        return meshing.disk_pair_half(setup.diameter_mm, **common)
    return meshing.disk_on_wall_half(setup.diameter_mm, setup.wall_length_mm,
                                     setup.wall_thickness_mm, setup.hinge, **common)


def _node_at(points, xy) -> int:
    distance = np.linalg.norm(points - np.asarray(xy), axis=1)
    node = int(np.argmin(distance))
    if distance[node] > 1e-9:
        raise RuntimeError(f"no mesh node at {xy}")  # a recipe bug, not a user error
    return node


def _inside(fem_mesh, edges):
    """Centroid of the triangle next to each boundary edge."""
    mesh = fem_mesh.mesh
    key = {tuple(sorted(f)): i for i, f in enumerate(mesh.facets.T)}
    facets = np.array([key[tuple(sorted(e))] for e in edges])
    elements = mesh.f2t[0, facets]
    return mesh.p[:, mesh.t[:, elements]].mean(axis=1).T


def _contact_model(setup: ContactSetup, fem_mesh):
    """Model, the loaded plate's dof, fixed dofs, and a function u -> approach."""
    h, r = setup.thickness_mm, setup.radius_mm
    e_p = setup.particle.youngs_modulus_mpa
    beta = setup.penalty
    if setup.case == "disk-plates":
        model = Model(fem_mesh, [Part("disk", setup.particle)], h, n_extra=1)
        plate = model.n_u
        model.add_contact(NodeToPlate(model.points, model.nodal_dofs, fem_mesh.edges("surface"),
                                      e_p, h, (0.0, r), (0.0, -1.0), plate, model.n_dofs, beta))
        fixed = np.concatenate([model.node_dofs(fem_mesh.nodes("sym_x"), 0),
                                model.node_dofs(fem_mesh.nodes("sym_y"), 1)])
        return model, plate, fixed, lambda u: 2.0 * u[plate]
    if setup.case == "disk-disk":
        model = Model(fem_mesh, [Part("disk_top", setup.particle),
                                 Part("disk_bottom", setup.particle)], h, n_extra=2)
        top, bottom = model.n_u, model.n_u + 1
        pts, dofs, n = model.points, model.nodal_dofs, model.n_dofs
        model.add_contact(NodeToPlate(pts, dofs, fem_mesh.edges("top_upper"), e_p, h,
                                      (0.0, 2 * r), (0.0, -1.0), top, n, beta))
        model.add_contact(NodeToPlate(pts, dofs, fem_mesh.edges("bottom_lower"), e_p, h,
                                      (0.0, -2 * r), (0.0, 1.0), bottom, n, beta))
        master = fem_mesh.edges("bottom_upper")
        model.add_contact(NodeToSegment(pts, dofs, fem_mesh.edges("top_lower"), master,
                                        _inside(fem_mesh, master), e_p, h, n, beta))
        fixed = np.concatenate([model.node_dofs(fem_mesh.nodes("sym_x"), 0), [bottom]])
        c_top = dofs[1, _node_at(pts, (0.0, r))]
        c_bottom = dofs[1, _node_at(pts, (0.0, -r))]
        return model, top, fixed, lambda u: u[c_bottom] - u[c_top]
    model = Model(fem_mesh, [Part("disk", setup.particle), Part("wall", setup.wall)], h,
                  n_extra=1)
    plate = model.n_u
    pts, dofs, n = model.points, model.nodal_dofs, model.n_dofs
    model.add_contact(NodeToPlate(pts, dofs, fem_mesh.edges("disk_upper"), e_p, h,
                                  (0.0, 2 * r), (0.0, -1.0), plate, n, beta))
    master = fem_mesh.edges("wall_face")
    model.add_contact(NodeToSegment(pts, dofs, fem_mesh.edges("disk_lower"), master,
                                    _inside(fem_mesh, master),
                                    min(e_p, setup.wall.youngs_modulus_mpa), h, n, beta))
    fixed = np.concatenate([model.node_dofs(fem_mesh.nodes("sym_x"), 0),
                            model.node_dofs(fem_mesh.nodes("wall_back"), 1)])
    centre = dofs[1, _node_at(pts, (0.0, r))]
    line = dofs[1, _node_at(pts, (0.0, -setup.wall_thickness_mm / 2.0))]
    return model, plate, fixed, lambda u: u[line] - u[centre]


def _frames(model, steps, loads) -> FieldFrames:
    pressures = []
    for step in steps:
        nodal = np.zeros(model.mesh.nvertices)
        for state in step.contacts:
            np.maximum.at(nodal, state.nodes, state.pressure)
        pressures.append(nodal)
    return FieldFrames(model.points.copy(), model.mesh.t.T.copy(), np.asarray(loads, float),
                       [model.displacement(s.u) for s in steps],
                       [model.von_mises(s.u) for s in steps], pressures)


def contact_curve(setup: ContactSetup, forces_n, options: NewtonOptions = DEFAULT_OPTIONS,
                  mesh_dir=None, progress: bool = False, keep_fields: bool = True
                  ) -> ContactCurve:
    """Run the contact experiment ``setup.case`` at the increasing ``forces_n`` (N).

    Each force is a load step from the previous one (Newton's method); the
    results are those of the full (unreduced) problem: forces and approaches of
    the whole disk.
    """
    forces = _forces(forces_n)
    check_contact(setup, forces)
    size = setup.contact_size(forces[0])
    fem_mesh = _mesh(setup, size, mesh_dir)
    model, plate, fixed, approach = _contact_model(setup, fem_mesh)
    log.info("%s: %d nodes, contact size %.4g mm, %d forces", setup.case,
             model.mesh.nvertices, size, len(forces))

    def external(force):
        f = np.zeros(model.n_dofs)
        f[plate] = force / 2.0  # the modelled half of the contact
        return f

    timings = Timings()
    steps = solve(model, forces, fixed, lambda force: np.zeros(len(fixed)), external, options,
                  progress=progress, timings=timings)
    # the experiment's own contact (plates: the plate; otherwise the disk-wall/disk-disk one)
    measured = 0 if setup.case == "disk-plates" else -1
    widths, edges, peaks = [], [], []
    for step in steps:
        state = step.contacts[measured]
        x = np.abs(model.points[state.nodes, 0] + step.u[model.nodal_dofs[0, state.nodes]])
        weight = state.forces
        total = weight.sum()
        widths.append(2.0 * math.sqrt(np.sum(weight * x**2) / total) if total > 0 else 0.0)
        edges.append(float(x[weight > 0].max()) if total > 0 else 0.0)
        peaks.append(float(state.pressure.max()))
    return ContactCurve(
        setup=setup, force_n=forces, approach_mm=np.array([approach(s.u) for s in steps]),
        half_width_mm=np.array(widths), contact_edge_mm=np.array(edges),
        peak_pressure_mpa=np.array(peaks),
        newton_iterations=np.array([s.iterations for s in steps]),
        n_nodes=model.mesh.nvertices, contact_size_mm=size, timings=timings,
        fields=_frames(model, steps, forces) if keep_fields else None)


def _clamp_and_move(model, fem_mesh, clamp, end, motion):
    """Fixed dofs (clamp, end) and the prescribed values as a function of the load."""
    clamp_nodes, end_nodes = fem_mesh.nodes(clamp), fem_mesh.nodes(end)
    fixed = np.concatenate([model.node_dofs(clamp_nodes), model.node_dofs(end_nodes)])
    n_clamp = 2 * len(clamp_nodes)
    reference = model.points[end_nodes]

    def prescribed(load):
        values = np.zeros(len(fixed))
        values[n_clamp:] = motion(reference, load).ravel()
        return values

    return fixed, prescribed, end_nodes


def hinge_bend(material: Material = PLA, thickness_mm=10.0, wall_thickness_mm=2.0,
               hinge: Hinge | None = None, max_rotation_rad=0.3, n_steps=10,
               law="neo-hookean", fit_rotation_rad=0.1, mesh_dir=None,
               options: NewtonOptions = DEFAULT_OPTIONS, progress=False) -> StructureCurve:
    """Moment-rotation of one flexure hinge as printed; ``stiffness`` is k_theta (N mm / rad).

    The wall end of :func:`multiscale.fem.meshing.hinge` (default hinge: the design's,
    :func:`multiscale.geometry.default_hinge`), clamped at the node; its far end face
    turns rigidly by theta about the neck's centre; the moment is that of the reactions
    on it about the centre, in the current configuration (reference configuration and
    infinitesimal rotation for ``law="linear"``). k_theta is the secant M / theta over
    the steps up to ``fit_rotation_rad`` (least squares through the origin).
    """
    hinge = default_hinge() if hinge is None else hinge
    fem_mesh = meshing.hinge(wall_thickness_mm, hinge, mesh_dir=mesh_dir)
    model = Model(fem_mesh, [Part("hinge", material, law)], thickness_mm)

    linear = law == "linear"

    def turn(x, theta):
        if linear:  # the infinitesimal rotation, consistent with small strains
            return theta * np.column_stack([-x[:, 1], x[:, 0]])
        c, s = math.cos(theta), math.sin(theta)
        return x @ np.array([[c, s], [-s, c]]) - x

    fixed, prescribed, end = _clamp_and_move(model, fem_mesh, "clamp", "end", turn)
    angles = np.linspace(max_rotation_rad / n_steps, max_rotation_rad, n_steps)
    steps = solve(model, angles, fixed, prescribed, lambda a: np.zeros(model.n_dofs), options,
                  progress=progress)
    moments = []
    for step in steps:
        x = model.points[end] + (0.0 if linear else model.displacement(step.u)[end])
        f = step.reactions[model.nodal_dofs[:, end]].T
        moments.append(float(np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])))
    moments = np.array(moments)
    use = angles <= fit_rotation_rad + 1e-12
    use = use if use.any() else np.arange(len(angles)) == 0
    k_theta = float(np.sum(moments[use] * angles[use]) / np.sum(angles[use] ** 2))
    params = {"youngs_modulus_mpa": material.youngs_modulus_mpa,
              "poisson_ratio": material.poisson_ratio, "plane": material.plane, "law": law,
              "thickness_mm": thickness_mm, "wall_thickness_mm": wall_thickness_mm,
              "hinge": hinge.to_dict(), "fit_rotation_rad": fit_rotation_rad}
    return StructureCurve("hinge", angles, moments, k_theta,
                          np.array([s.iterations for s in steps]), params,
                          _frames(model, steps, angles))


def wall_pull(material: Material = PLA, thickness_mm=10.0, length_mm=20.0,
              wall_thickness_mm=2.0, hinge: Hinge | None = None,
              max_extension_mm=0.01, n_steps=2, mesh_dir=None,
              options: NewtonOptions = DEFAULT_OPTIONS) -> StructureCurve:
    """Axial force-extension of a wall (node to node, its hinge at each end); gives k_s.

    The left end is clamped, the right end moved by the extension along the
    wall (its transverse motion held). Linear elasticity.
    """
    hinge = default_hinge() if hinge is None else hinge
    fem_mesh = meshing.wall_segment(length_mm, wall_thickness_mm, hinge, mesh_dir=mesh_dir)
    model = Model(fem_mesh, [Part("wall", material)], thickness_mm)
    fixed, prescribed, end = _clamp_and_move(
        model, fem_mesh, "end_left", "end_right",
        lambda x, e: np.column_stack([np.full(len(x), e), np.zeros(len(x))]))
    extensions = np.linspace(max_extension_mm / n_steps, max_extension_mm, n_steps)
    steps = solve(model, extensions, fixed, prescribed, lambda e: np.zeros(model.n_dofs),
                  options)
    forces = np.array([float(s.reactions[model.nodal_dofs[0, end]].sum()) for s in steps])
    k_s = float(np.sum(forces * extensions) / np.sum(extensions**2))
    params = {"youngs_modulus_mpa": material.youngs_modulus_mpa,
              "poisson_ratio": material.poisson_ratio, "plane": material.plane,
              "thickness_mm": thickness_mm, "length_mm": length_mm,
              "wall_thickness_mm": wall_thickness_mm, "hinge": hinge.to_dict()}
    return StructureCurve("wall", extensions, forces, k_s,
                          np.array([s.iterations for s in steps]), params,
                          _frames(model, steps, extensions))


def with_penalty(setup: ContactSetup, factor: float) -> ContactSetup:
    """A copy of ``setup`` with the penalty scaled by ``factor``."""
    return replace(setup, penalty=setup.penalty * factor)
