"""Benchmarks of the kernel against independent oracles (OpenCASCADE, mpmath)."""
