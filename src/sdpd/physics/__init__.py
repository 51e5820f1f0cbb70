"""Pure physics functions and small parameter objects: smoothing kernels W(r) and F(r)
(:mod:`.kernels`), equations of state P(rho) (:mod:`.eos`), the counter-based pair random numbers
(:mod:`.noise`) and the fundamental relations U(S, V) of a particle (:mod:`.thermodynamics`)."""
