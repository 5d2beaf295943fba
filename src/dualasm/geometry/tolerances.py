"""Named tolerances, in one place."""

#: Orthonormality and equality of rotation matrices.
ROTATION_ATOL = 1e-9
#: Two parts overlap when their intersection volume exceeds this [m^3] (1 mm^3).
OVERLAP_VOLUME = 1e-9
#: A start pose that had to be moved by more than this along z to rest on the table is reported [m].
SETTLE_REPORT = 1e-3
#: Start poses whose rotation differs from a stable placement by less than this count as stable [rad].
STABLE_ANGLE = 0.035
#: A removal vector shorter than this cannot be normalised.
MIN_VECTOR_NORM = 1e-9
#: Solids closer than this count as touching, so as colliding, in the fast checks [m]
#: (coal's exact checks report contact at about this distance).
CONTACT = 1e-6
