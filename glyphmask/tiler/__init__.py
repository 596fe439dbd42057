"""The tiler: the floor below scenes and text stroking.

``primitives`` turns shapes into snapped half-plane and disc primitives (SceneBuilder), ``stroke`` turns
segments and polylines into those primitives, and ``tiles`` bins them into tiles and drives the tile
kernels (glyphmask.kernels.tiles). Nothing here imports the scene or text layers above it.
"""
