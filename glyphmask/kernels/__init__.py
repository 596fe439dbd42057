"""Numba kernels: pure functions over preallocated arrays, no classes."""
