"""What is painted: the canvas, the palette, pattern SVGs, makeups, and the Drawing.

The first stage of the pipeline (bank → bind → accumulate → render); it depends on nothing
but :mod:`lianpu.errors`, :mod:`lianpu._util` and the compiled kernels.
"""
