"""Generated JAX code of the built-in models; written by ``python -m dynamics.generate``."""
