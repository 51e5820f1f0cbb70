"""The package version (one place; ``sdpd.__version__``)."""
__version__ = "0.1.0"
