"""Pure physics functions and small parameter objects: smoothing kernels W(r) and F(r)
(:mod:`.kernels`), equations of state P(rho) (:mod:`.eos`), the counter-based pair random numbers
(:mod:`.noise`) and the fundamental relations U(S, V) of a particle (:mod:`.thermodynamics`)."""

# The floating-point freedoms every compiled loop of the package allows (numba ``fastmath``):
# no NaN, no infinity, no signed zero.  They let the compiler fold the literal zeros of the 2D
# passes (0.0 * x -> 0.0) but change no finite result.  Reassociation and contraction into
# fused multiply-adds are left out on purpose: with them the last bit of a sum depends on the
# code around it (whether a pass also accumulates the virial, whether a plug-in was inlined
# or loaded from numba's cache), and a trajectory would depend on which outputs were asked for.
FASTMATH = {"nnan", "ninf", "nsz"}
