# SPDX-License-Identifier: GPL-3.0-or-later
"""The quasi-static aeroelastic velocity loop of snapfoam (driver side).

foamdict   -- a reader for the small OpenFOAM dictionaries the loop needs
config     -- the case's system/velocityLoop, validated, and its schedule
foamrun    -- runs one OpenFOAM flow solve for a shape and a velocity
coupling   -- coupling schemes (lagged step, relaxed fixed point) behind one interface
record     -- the atomic record of finished steps (resume) and the outputs
"""
