"""The pair engine: one density pass and one force pass, written once, into which kernels and
models are plugged by code generation (see :mod:`sdpd.engine.codegen`)."""
from .codegen import PassVariant, cache_dir, compile_passes
from .pairs import PairEngine

__all__ = ["PassVariant", "compile_passes", "cache_dir", "PairEngine"]
