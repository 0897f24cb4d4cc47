"""The export formats of :meth:`lianpu.Animation.write`, one module each."""
