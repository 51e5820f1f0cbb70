"""Measurements: time-series statistics and fits (:mod:`.measurements`), thermodynamic
observables (:mod:`.observables`), observables of thermal models (:mod:`.thermal`), transport
coefficients (:mod:`.transport`), analytic reference flows (:mod:`.reference_flows`) and
resolution studies (:mod:`.resolution`)."""
