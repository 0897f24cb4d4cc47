"""Drawings to pictures: rasters, SVG documents, matplotlib plots and files."""
