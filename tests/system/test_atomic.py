"""Nothing lost: every file lianpu writes appears whole or not at all, never replaces an
existing file unless told to, and a killed run leaves no half-written file behind.

Every writer goes through :func:`lianpu._util.files.write_atomic` (the audit is a test below);
here it is killed with SIGKILL mid-write and just before it names the file, and each writer
of the package is shown to refuse an existing file without ``overwrite``/``--force``.
"""

import ast
import contextlib
import io
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

import lianpu
from lianpu._util.files import write_atomic
from lianpu.cli.main import main
from lianpu.errors import InputError, LianpuError, WriteError
from paths import TESTS

DATA = TESTS / "data" / "bank"
PACKAGE = Path(lianpu.__file__).parent
SIZE = 64 << 20  # bytes the killed writer writes: long enough to be caught in the middle

# A child that writes SIZE bytes of "new" through write_atomic, slowly (a pause per chunk of
# os.write, or a long one in fsync, as the mode says), so that the parent can kill it at a
# known stage.
KILLED = textwrap.dedent("""
    import os, sys, time
    import lianpu._util.files as files

    path, mode, size = sys.argv[1], sys.argv[2], int(sys.argv[3])
    real_write, real_fsync = os.write, os.fsync

    def slow_write(fd, data):
        time.sleep(0.005)
        return real_write(fd, data)

    def stuck_fsync(fd):
        real_fsync(fd)
        print("synced", flush=True)
        time.sleep(60)

    if mode == "mid-write":
        files.os.write = slow_write
    else:
        files.os.fsync = stuck_fsync
    print("writing", flush=True)
    files.write_atomic(path, b"n" * size, overwrite=True)
    print("done", flush=True)
""")


def _written(pid: int) -> int:
    for line in Path(f"/proc/{pid}/io").read_text().splitlines():
        if line.startswith("wchar:"):
            return int(line.split()[1])
    raise AssertionError("no wchar in /proc/<pid>/io")


@pytest.mark.skipif(not Path("/proc/self/io").exists(), reason="needs Linux /proc/<pid>/io")
@pytest.mark.parametrize("before", ["old file", "no file"])
@pytest.mark.parametrize("stage", ["mid-write", "before the rename"])
def test_sigkill_leaves_the_old_file_or_none(tmp_path, before, stage):
    folder = tmp_path / "out"
    folder.mkdir()
    path = folder / "export.bin"
    old = b"old content\n" * 1000
    if before == "old file":
        path.write_bytes(old)
    with subprocess.Popen([sys.executable, "-c", KILLED, str(path), stage, str(SIZE)],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as child:
        try:
            assert child.stdout.readline().strip() == "writing", child.stderr.read()
            base = _written(child.pid)
            if stage == "mid-write":
                deadline = time.monotonic() + 30
                while _written(child.pid) - base < SIZE // 8:  # well into the payload
                    assert child.poll() is None and time.monotonic() < deadline, "not killed"
                    time.sleep(0.002)
                assert _written(child.pid) - base < SIZE, "finished before the kill"
            else:
                assert child.stdout.readline().strip() == "synced"
        finally:
            child.send_signal(signal.SIGKILL)
    assert child.returncode == -signal.SIGKILL
    if before == "old file":
        assert path.read_bytes() == old  # whole, and the old one
    else:
        assert not path.exists()
    # Nothing half-written under another name either: the data went to an unnamed file.
    assert sorted(os.listdir(folder)) == (["export.bin"] if before == "old file" else [])


def test_a_killed_render_leaves_a_whole_picture(tmp_path):
    # The real command, killed late in its run (timed from one full run): every time the
    # file is the old picture or a complete new one, and nothing else is in the folder.
    out = tmp_path / "face.png"
    args = [sys.executable, "-m", "lianpu", "render", "--bank", str(DATA), "--makeup",
            "test_face", "-o", str(out), "--size", "600", "--force"]
    t0 = time.monotonic()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    full = time.monotonic() - t0
    old = out.read_bytes()
    for fraction in (0.5, 0.8, 0.95):
        out.write_bytes(old[:-1] + b"\0")  # "old": a different, recognisable file
        before = out.read_bytes()
        child = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(fraction * full)
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=60)
        data = out.read_bytes()
        if data != before:  # the kill came after the rename: the whole new picture
            image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
            assert data == old and image.shape == (750, 600, 4), "a torn PNG"
        assert os.listdir(tmp_path) == ["face.png"]


# -- write_atomic itself -------------------------------------------------------------------

def test_write_atomic_refuses_an_existing_file(tmp_path):
    path = write_atomic(tmp_path / "a" / "x.txt", "first")  # the folder is created
    with pytest.raises(InputError, match=r"x\.txt: exists; pass overwrite=True"):
        write_atomic(path, "second")
    assert path.read_text() == "first"
    write_atomic(path, b"second", overwrite=True)
    assert path.read_bytes() == b"second"
    assert os.listdir(path.parent) == ["x.txt"]


def test_write_atomic_keeps_the_permissions_it_replaces(tmp_path):
    path = write_atomic(tmp_path / "x.txt", "first")
    path.chmod(0o600)
    write_atomic(path, "second", overwrite=True)
    assert path.stat().st_mode & 0o777 == 0o600


def test_write_atomic_names_a_file_it_cannot_write(tmp_path):
    (tmp_path / "file").write_text("in the way")
    with pytest.raises(WriteError, match=r"file/x\.txt: cannot be written") as info:
        write_atomic(tmp_path / "file" / "x.txt", "data")
    assert isinstance(info.value, OSError) and isinstance(info.value, LianpuError)
    (tmp_path / "folder").mkdir()
    with pytest.raises(WriteError, match=r"folder: cannot be written"):
        write_atomic(tmp_path / "folder", "data", overwrite=True)
    assert sorted(os.listdir(tmp_path)) == ["file", "folder"]
    assert os.listdir(tmp_path / "folder") == []


def test_write_atomic_without_unnamed_files(tmp_path, monkeypatch):
    # Where O_TMPFILE is missing: a hidden named temporary, still no clobbering, no leftover.
    import lianpu._util.files as files

    monkeypatch.delattr(files.os, "O_TMPFILE", raising=False)
    path = write_atomic(tmp_path / "x.txt", "first")
    with pytest.raises(InputError, match="exists"):
        write_atomic(path, "second")
    write_atomic(path, "third", overwrite=True)
    assert path.read_text() == "third" and os.listdir(tmp_path) == ["x.txt"]


# -- the audit: every place the package writes goes through write_atomic ---------------

# Calls that write, whatever they are called on ...
WRITES = {"write_bytes", "write_text", "imwrite", "savefig", "mkdir", "makedirs", "touch",
          "unlink", "rename", "rmtree", "to_csv", "dump"}
# ... and those that write when called on os or shutil (str.replace is no write).
OS_WRITES = {"replace", "remove", "link", "symlink", "write", "copy", "copyfile", "move"}
# Where a write is the point: (module, call) -> why.
ALLOWED = {
    ("_util/files.py", "os.open"): "write_atomic's own unnamed or temporary file",
    ("_util/files.py", "os.write"): "write_atomic writes its own file",
    ("_util/files.py", "os.link"): "write_atomic names its file",
    ("_util/files.py", "os.replace"): "write_atomic renames its temporary file",
    ("_util/files.py", "os.unlink"): "write_atomic removes its temporary file",
    ("_util/files.py", "mkdir"): "write_atomic creates the destination folder",
    ("_util/files.py", "os.mkdir"): "staged_folder's hidden folder",
    ("_util/files.py", "os.rename"): "staged_folder names its folder; sweep_stale puts one back",
    ("_util/files.py", "shutil.rmtree"): "staged_folder and sweep_stale remove hidden temporaries",
    ("_util/files.py", "unlink"): "staged_file removes its hidden temporary",
    ("animate/export/png.py", "open"): "PNG frames, inside the hidden folder of staged_folder",
    ("cli/main.py", "os.open"): "/dev/null, for stdout after writing to it failed",
    ("comparison/figures.py", "savefig"): "into a BytesIO; write_atomic writes the bytes",
}


def _writes(node: ast.Call) -> str | None:
    """The name of the write a call makes, or None."""
    f = node.func
    if isinstance(f, ast.Name) and f.id == "open":
        modes = [a for a in node.args[1:2]] + [k.value for k in node.keywords if k.arg == "mode"]
        mode = modes[0].value if modes and isinstance(modes[0], ast.Constant) else "r"
        return "open" if set(mode) & set("wax+") else None
    if not isinstance(f, ast.Attribute):
        return None
    owner = f.value.id if isinstance(f.value, ast.Name) else None
    if owner == "os" and f.attr == "open":
        flags = {n.attr for n in ast.walk(node.args[1]) if isinstance(n, ast.Attribute)}
        return "os.open" if flags - {"O_RDONLY", "O_DIRECTORY"} else None
    if owner in ("os", "shutil") and f.attr in OS_WRITES | WRITES:
        return f"{owner}.{f.attr}"
    return f.attr if f.attr in WRITES else None


def test_every_writer_goes_through_write_atomic():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            what = _writes(node) if isinstance(node, ast.Call) else None
            if what and (name, what) not in ALLOWED:
                found.append(f"{name}:{node.lineno}: {what}(...)")
    assert not found, "writes outside write_atomic:\n" + "\n".join(sorted(found))
    # And the audit sees them: write_atomic's own calls are found.
    source = ast.parse((PACKAGE / "_util" / "files.py").read_text(encoding="utf-8"))
    seen = {_writes(n) for n in ast.walk(source) if isinstance(n, ast.Call)}
    assert {"os.open", "os.write", "os.link", "os.replace", "mkdir"} <= seen


# -- each writer refuses to overwrite -------------------------------------------------------

def _cli(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(args)
    return status, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_render_refuses_to_overwrite(tmp_path, suffix):
    from lianpu.render.files import write_render

    makeup = lianpu.PatternBank(DATA, bundled=False).makeup("test_face")
    path = tmp_path / f"face{suffix}"
    path.write_bytes(b"mine")
    with pytest.raises(InputError, match="exists"):
        write_render(makeup, path, size=32, overwrite=False)
    status, _, err = _cli(["render", "--bank", str(DATA), "--makeup", "test_face", "-o",
                           str(path), "--size", "32"])
    assert status == 2 and "exists" in err and "--force" in err
    assert path.read_bytes() == b"mine"
    assert _cli(["render", "--bank", str(DATA), "--makeup", "test_face", "-o", str(path),
                 "--size", "32", "--force"])[0] == 0
    assert path.read_bytes() != b"mine"


@pytest.mark.parametrize("existing", ["compare.csv", "regions.csv",
                                      "figures/metrics-vs-intensity.png",
                                      "figures/crops-guan_yu-angry.png"])
def test_compare_refuses_to_overwrite_before_any_work(tmp_path, existing, monkeypatch):
    import lianpu.comparison.sweep as sweep

    (tmp_path / existing).parent.mkdir(parents=True, exist_ok=True)
    (tmp_path / existing).write_bytes(b"mine")
    monkeypatch.setattr(sweep, "_run", lambda *a: pytest.fail("work started"))
    with pytest.raises(InputError, match=f"{Path(existing).name}: exists"):
        lianpu.compare("guan_yu", "angry", 1.0, "nearest", 64, zooms=(1, 4), out=tmp_path,
                       overwrite=False)
    status, _, err = _cli(["compare", "--makeup", "guan_yu", "--expression", "angry",
                           "--intensity", "1", "--method", "nearest", "--resolution", "64",
                           "--zoom", "1,4", "--out", str(tmp_path), "--jobs", "1"])
    assert status == 2 and "exists" in err
    files = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert files == [existing] and (tmp_path / existing).read_bytes() == b"mine"


def test_bank_check_keeps_an_existing_sheet(tmp_path):
    sheet = tmp_path / "sheet.png"
    sheet.write_bytes(b"mine")
    status, out, _ = _cli(["bank", "check", str(DATA), "--sheet", str(sheet), "--cell", "32"])
    assert status == 0 and "not writing the contact sheet" in out
    assert sheet.read_bytes() == b"mine"


def test_au_bank_lattices_replaces_only_the_lattices_atomically(tmp_path, monkeypatch):
    # `lianpu au-bank lattices` recomputes the boxes of lattices.toml (keeping degrees, pads
    # and weights): unchanged boxes write nothing, changed ones need --force, and then only
    # that one file is replaced, through write_atomic.
    import shutil

    import lianpu._util.files as files
    from lianpu.au.aubank import au_bank_path

    folder = tmp_path / "au_bank"
    shutil.copytree(au_bank_path(), folder, ignore=shutil.ignore_patterns("authoring"))
    writes = []
    real = files.write_atomic
    monkeypatch.setattr(files, "write_atomic",
                        lambda path, data, **kw: writes.append((Path(path), kw))
                        or real(path, data, **kw))
    status, out, _ = _cli(["au-bank", "lattices", "--au-bank", str(folder)])
    assert status == 0 and "unchanged" in out and writes == []

    lattices = folder / "lattices.toml"
    # The field's pad widened by one unit: its box grows, the others stay.
    edited = lattices.read_text(encoding="utf-8").replace("pad = 8\nbox = [83, 0, 917, 1250]",
                                                          "pad = 9\nbox = [83, 0, 917, 1250]")
    assert edited != lattices.read_text(encoding="utf-8")
    lattices.write_text(edited, encoding="utf-8")
    before = {p.name: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    status, _, err = _cli(["au-bank", "lattices", "--au-bank", str(folder)])
    assert status == 2 and "--force" in err and writes == []
    assert lattices.read_text(encoding="utf-8") == edited

    status, out, _ = _cli(["au-bank", "lattices", "--au-bank", str(folder), "--force"])
    assert status == 0 and "wrote" in out
    assert writes == [(lattices, {"overwrite": True})]
    after = {p.name: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    assert set(after) == set(before)
    assert {k for k in after if after[k] != before[k]} == {"lattices.toml"}
    assert "box = [82, -1, 918, 1251]" in lattices.read_text(encoding="utf-8")


def test_demo_refuses_to_overwrite(tmp_path):
    from lianpu.cli.demo import render_demo

    (tmp_path / "demo.svg").write_text("mine")
    with pytest.raises(InputError, match=r"demo\.svg: exists"):
        render_demo(tmp_path, overwrite=False)
    status, _, err = _cli(["demo", "--out", str(tmp_path)])
    assert status == 2 and "demo.svg: exists" in err
    assert os.listdir(tmp_path) == ["demo.svg"] and (tmp_path / "demo.svg").read_text() == "mine"
