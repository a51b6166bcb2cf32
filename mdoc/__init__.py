"""mdoc: Model-Based Diffusion Optimal Control (MDOC) and MDOC-CBS."""
