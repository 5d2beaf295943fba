"""Named tolerances, in one place."""

#: Orthonormality and equality of rotation matrices.
ROTATION_ATOL = 1e-9
#: Two parts overlap when their intersection volume exceeds this [m^3] (1 mm^3).
OVERLAP_VOLUME = 1e-9
#: ... or by more than this share of the smaller part's volume (CAD's tessellation interferes).
OVERLAP_FRACTION = 1e-3
#: A start pose that had to be moved by more than this along z to rest on the table is reported [m].
SETTLE_REPORT = 1e-3
#: Start poses whose rotation differs from a stable placement by less than this count as stable [rad].
STABLE_ANGLE = 0.035
#: A removal vector shorter than this cannot be normalised.
MIN_VECTOR_NORM = 1e-9
#: Solids closer than this count as touching, so as colliding, in the fast checks [m]
#: (coal's exact checks report contact at about this distance).
CONTACT = 1e-6
#: Near contact the jaws stand open by this much off each side of the part [m].
OPEN_MARGIN = 0.005
#: The end of a precise straight move (a part seated): position [m], orientation [rad].
FINAL_POS_TOL = 5e-5
FINAL_ROT_TOL = 5e-4
#: Joint values equal within this count as equal (limits, continuity) [rad or m].
JOINT_ATOL = 1e-9
#: A part's final pose relative to the base, as checked in a bundle: position [m], orientation [rad].
POSE_POS_TOL = 1e-4
POSE_ROT_TOL = 1e-3
#: A joint's speed between two waypoints may exceed its velocity limit by this share (rounding).
SPEED_RTOL = 1e-6
#: A part whose lowest point is within this of the table top stands on the table: the table
#: blocks its free directions that point down [m].
TABLE_SUPPORT = 5e-4
