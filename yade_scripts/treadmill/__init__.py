"""The treadmill bed: a window of bed tiles that moves with the vehicle.

The window is a bed settled periodic along x at the window's own length, cut into
its ``n`` tiles (``yade_scripts/tiles.py``) and laid end to end on a bottom and
two side walls. Its rearmost and frontmost tiles are held still (every degree of
freedom blocked): the front one keeps the exact settled state the next tile joins
on, the rear one holds the rut's end. Once the vehicle is one tile further from
the rear edge than where it started, the rear tile's clumps are moved ahead of the
front one and put back exactly as the settled bed had them (positions,
orientations, at rest, their old contacts dropped): a fresh copy of that tile, whose
back face is the one the front tile's front face settled against across the
period. The next tile becomes the held rear one. At the next sample, once a step
has made the new tile's contacts, each is given the settled bed's history for it
(Hertz-Mindlin's elastic shear force and rolling moments), and the old front tile
is released: the tiles then lie as the settled bed did, contact forces included,
and do not relax from contacts that have lost their shear.
So the vehicle drives on ``n`` different tiles, the settled bed again each window
length, not on one tile over and over (a soil periodic at the tile's few grains,
whose runs would sample the packing of a single tile). Moved, not erased and
appended: YADE keeps a slot of its body container, and of the collider's and force
container's arrays, for every body ever inserted (about 1.6 KiB a body with steps
between the moves, measured on this build), so a window that erased and appended
its tiles grew in memory with the distance driven. The number of spheres, the
bodies' ids, the memory and the cost of a step stay those of the window however
far the vehicle drives.

The modules: ``soil`` (the settled soil read from the bed file), ``window`` (the window
built and moved on, :class:`window.Window` its state), ``bodies`` (a tile's clumps in the
scene), ``contacts`` (the settled history laid on a tile's contacts), ``parking`` (the pool
of clumps for tiles of other clump counts) and ``joins`` (each join watched, and a fixed
bed's control for it). Runs inside YADE.
"""
