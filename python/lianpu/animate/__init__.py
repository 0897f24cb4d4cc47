"""Expressions over time: keyframes and tracks to clips, exported as GIF, MP4, SVG or PNGs."""
