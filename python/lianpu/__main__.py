"""``python -m lianpu``: the command line (:mod:`lianpu.cli`)."""

from lianpu.cli.main import main

if __name__ == "__main__":
    raise SystemExit(main())
