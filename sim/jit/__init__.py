"""sim.jit: where the compiled per-tick kernels live between processes (numba's cache).

Owns ``cache`` (the cache directory keyed by a hash of every kernel module's source, set before
numba loads). The kernels themselves stay in the stage packages that own them (avoidance,
backends, control, execution, scene, trial). Imports nothing of sim (sim/__init__ runs it first).
"""
