"""Are a disk's contacts independent? The FEM of one disk between 2, 3 and 4 rigid plates.

The DEM gives every contact its own force-overlap law, calibrated on a disk with two
opposite contacts. A disk of a cell carries three or four. Here one PLA disk (plane
stress, h = 10 mm) is pressed by 2 (opposite), 3 (at 120 degrees) and 4 (at 90 degrees)
frictionless rigid plates with the same force each, its centre held; the per-contact
approach (each plate's advance towards the centre) is compared with the two-plate one.

    python benchmarks/contact_additivity.py [DIAMETER_MM]   (default 16.2, the N7 disks)

Measured (16.2 mm, 2 cores): 3 plates 0.945-0.970 of the two-plate approach at 0.2-5 N,
4 plates 0.921-0.936: the pair law is 3-8 % too compliant for a disk of a cell.
"""
import math
import sys
import tempfile

import numpy as np

from multiscale.fem import meshing
from multiscale.fem.contact import NodeToPlate
from multiscale.fem.materials import Material
from multiscale.fem.solver import Model, NewtonOptions, Part, solve

D = float(sys.argv[1]) if len(sys.argv) > 1 else 16.2
h = 10.0
mat = Material()
E = mat.youngs_modulus_mpa
r = D / 2
forces = np.array([0.2, 1.0, 5.0])


def run(angles):
    fm = meshing.disk(D, contact_angles_deg=angles, contact_size_mm=0.01, grading=8.0,
                      size_mm=1.0, mesh_dir=tempfile.mkdtemp())
    model = Model(fm, [Part("disk", mat)], h, n_extra=len(angles))
    pts, dofs = model.points, model.nodal_dofs
    plates = []
    for i, a in enumerate(angles):
        n = np.array([math.cos(math.radians(a)), math.sin(math.radians(a))])
        dof = model.n_u + i
        surf = np.unique(fm.edges("surface"))
        reach = float((pts[surf] @ n).max())  # the plate touches the outermost node
        model.add_contact(NodeToPlate(pts, dofs, fm.edges("surface"), E, h,
                                      (reach - 1e-9) * n, -n, dof, model.n_dofs))
        plates.append((dof, n))
    centre = int(np.argmin(np.linalg.norm(pts, axis=1)))
    # a node on the axis of the first plate, half way out: no motion across that axis
    n0 = plates[0][1]
    axis_node = int(np.argmin(np.linalg.norm(pts - 0.5 * r * n0, axis=1)))
    t0 = np.array([-n0[1], n0[0]])
    comp = 0 if abs(t0[0]) > abs(t0[1]) else 1
    fixed = np.array([dofs[0, centre], dofs[1, centre], dofs[comp, axis_node]])

    def external(F):
        f = np.zeros(model.n_dofs)
        for dof, _ in plates:
            f[dof] = F
        return f
    steps = solve(model, forces, fixed, lambda F: np.zeros(len(fixed)), external,
                  NewtonOptions(max_iterations=60))
    out = []
    for s in steps:
        out.append([s.u[dof] for dof, _ in plates])  # each plate's advance toward the centre
    return np.array(out), model.mesh.nvertices


two, n2 = run((90.0, 270.0))
three, n3 = run((90.0, 210.0, 330.0))
four, n4 = run((90.0, 180.0, 270.0, 0.0))
print("D", D, "nodes", n2, n3, n4)
for i, F in enumerate(forces):
    d2, d3, d4 = two[i].mean(), three[i].mean(), four[i].mean()
    print(f"F {F:5.1f} N: per-contact approach 2 plates {d2:.3e} mm, 3 plates {d3:.3e} "
          f"({d3 / d2:.3f}x; spread {np.ptp(three[i]) / d3:.1e}), 4 plates {d4:.3e} "
          f"({d4 / d2:.3f}x)")
