"""The physics settings' defaults (imports nothing, so the command line can read them)."""

#: Coulomb friction between parts, and between parts and the table (the paper's printed parts).
FRICTION = 0.5
#: Physics step [s].
TIMESTEP = 0.002
#: MuJoCo's ratio of frictional to normal constraint impedance. At 1 (its default) soft contacts
#: creep: a ring on a branch 15 degrees below horizontal slid 11 mm in 30 s where friction holds
#: it; at 10 (MuJoCo's advice for elliptic cones) it stays, at no extra cost.
IMPRATIO = 10.0
#: How stiff a closed hand's weld is: MuJoCo's (time constant [s], damping ratio).
WELD_SOLREF = (0.005, 1.0)
#: A placed part has left its seat when its centre of mass moves this far [m] from it, relative
#: to the base, or turns this far [deg].
TOLERANCE_M, TOLERANCE_DEG = 0.005, 10.0
#: Held still after the last waypoint, before the final poses are read [s].
SETTLE_S = 1.0
#: Mates' convex pieces reaching deeper than this into each other at the assembled pose [m] make a
#: seat unverifiable: the simulator would push the part out where the CAD has none.
OVERLAP_M = 0.0005
#: ASAP's stability rule (displacement after settling against 0.2 in its centimetre data) [m].
ASAP_DISPLACEMENT_M = 0.002
#: Probe: how fast gravity turns [deg/s] (slow enough to be quasi-static), about how many axes
#: across the removal direction, and the suggested threshold's margin above the angle at which
#: the part left [deg].
RATE_DEG_S, AZIMUTHS, MARGIN_DEG = 5.0, 4, 10.0
