"""The exceptions lianpu raises for bad input.

Every error a user can cause is a subclass of :class:`LianpuError` and also of the built-in
:class:`ValueError` (or :class:`TypeError`), so ``except ValueError`` keeps working; a file
that cannot be written is a :class:`WriteError`, also an :class:`OSError`. Each message
names the argument, file or field, what was expected and what came.
"""

__all__ = ["AUBankError", "AUDataError", "InputError", "LianpuError", "LianpuWarning",
           "MissingExtraError", "MissingFileError", "PatternError", "SvgError", "WriteError",
           "missing_file_error"]


#: Longest message an error keeps, characters. Values are quoted as excerpts
#: (:func:`lianpu._util.files.excerpt`); this bounds any that is not, since a value from a file
#: can be megabytes long.
MAX_MESSAGE = 2000


class LianpuError(Exception):
    """Base class of every error lianpu raises on purpose."""

    def __init__(self, *args):
        if len(args) == 1 and isinstance(args[0], str) and len(args[0]) > MAX_MESSAGE:
            # The start names the file and field, the end what came.
            m = args[0]
            head, tail = MAX_MESSAGE * 3 // 4, MAX_MESSAGE // 4
            args = (f"{m[:head]} ... [{len(m) - head - tail} characters left out] ... "
                    f"{m[-tail:]}",)
        super().__init__(*args)


class InputError(LianpuError, ValueError):
    """An argument has the wrong shape, dtype or value (raised by the compiled core too)."""


class PatternError(LianpuError, ValueError):
    """A pattern of the bank is malformed."""


class SvgError(PatternError):
    """An SVG file cannot be read as a pattern."""


class AUBankError(LianpuError, ValueError):
    """An action-unit bank file is malformed."""


class AUDataError(LianpuError, ValueError):
    """An AU data file (OpenFace, Py-Feat) is not what it claims to be."""


class WriteError(LianpuError, OSError):
    """A file cannot be written (no permission, no space, a folder in its place).

    Also an :class:`OSError`, so ``except OSError`` keeps working; the message names the
    file and the reason. Nothing is left half-written.
    """


class LianpuWarning(UserWarning):
    """Something lianpu did that may not be what was meant (a track resampled to few frames)."""


class MissingExtraError(LianpuError, ImportError):
    """A feature needs an optional package that is not installed.

    The message names the ``pip install "lianpu[...]"`` line that brings it; also an
    :class:`ImportError`, so ``except ImportError`` keeps working.
    """


class MissingFileError(LianpuError, FileNotFoundError):
    """A file lianpu was asked to read does not exist (also a :class:`FileNotFoundError`)."""


_MISSING: dict[type, type] = {}


def missing_file_error(kind: type[Exception]) -> type[Exception]:
    """The error for a missing file of a given kind: both ``kind`` and :class:`MissingFileError`.

    So ``read_au_file("nope.csv")`` raises an error that is an :class:`AUDataError`, a
    :class:`MissingFileError` and a :class:`FileNotFoundError` at once, and each of the
    three ``except`` clauses a caller might write catches it.
    """
    if issubclass(kind, MissingFileError):
        return kind
    if kind not in _MISSING:
        _MISSING[kind] = type(f"Missing{kind.__name__}", (MissingFileError, kind),
                              {"__module__": __name__, "__doc__": MissingFileError.__doc__})
    return _MISSING[kind]
