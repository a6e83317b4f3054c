"""Measurements on load ramps: cavity area strain, ellipse fit, moduli, rearrangements.

Pure numpy/scipy functions of positions, forces and contact networks (DESIGN.md
section 4); they know nothing of how the ramps were computed. Units: mm, N, MPa.
"""

from multiscale.measure.affine import (
    affine_fit,
    affine_shear_strain,
    deviatoric_strain,
    right_stretch,
    signed_shear_strain,
)
from multiscale.measure.area import area_strain, cavity_area
from multiscale.measure.ellipse import EllipseFit, fit_ellipse
from multiscale.measure.moduli import (
    BulkModulusCurve,
    ShearModulusFit,
    bulk_modulus,
    g_over_b,
    local_slope,
    normalised,
    shear_modulus,
    shear_strain,
    shear_stress,
)
from multiscale.measure.rearrangements import (
    CompressionFraction,
    Rearrangement,
    StrainSplit,
    compression_fraction,
    find_rearrangements,
    mean_compression_fraction,
    network_of,
    split_strain,
)

__all__ = [
    "BulkModulusCurve",
    "CompressionFraction",
    "EllipseFit",
    "Rearrangement",
    "ShearModulusFit",
    "StrainSplit",
    "affine_fit",
    "affine_shear_strain",
    "area_strain",
    "bulk_modulus",
    "cavity_area",
    "deviatoric_strain",
    "compression_fraction",
    "find_rearrangements",
    "fit_ellipse",
    "g_over_b",
    "local_slope",
    "mean_compression_fraction",
    "network_of",
    "normalised",
    "right_stretch",
    "shear_modulus",
    "shear_strain",
    "shear_stress",
    "signed_shear_strain",
    "split_strain",
]
