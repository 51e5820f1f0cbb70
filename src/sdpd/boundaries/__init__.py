"""Boundaries: planar walls of frozen particles (:mod:`.walls`), curved walls — cylinders and
spheres (:mod:`.curved`) — the Lees-Edwards sheared periodic boundary (:mod:`.lees_edwards`) and its
oscillatory form (:mod:`.oscillatory_shear`)."""
