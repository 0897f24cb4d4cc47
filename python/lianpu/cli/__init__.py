"""The ``lianpu`` command line and the demo job."""
