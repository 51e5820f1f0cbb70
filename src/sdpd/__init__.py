"""sdpd: smoothed dissipative particle dynamics in Python (Español & Revenga 2003;
Ellero & Español 2018).  See ``shared/physics/SDPD-spec.md`` for the equations."""
__version__ = "0.1.0"
