"""Boundaries: planar walls of frozen particles (:mod:`.walls`), curved walls — cylinders and
spheres (:mod:`.curved`) — and the Lees-Edwards sheared periodic boundary (:mod:`.lees_edwards`)."""
