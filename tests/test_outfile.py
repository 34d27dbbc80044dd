"""Writing a file never damages what its path points to (gr1split/outfile.py).

One test per row of the rules in the module's docstring, through the CLI
where a user would meet it, and a sweep: every command and every format that
writes a file goes through :func:`gr1split.outfile.output`.
"""

from __future__ import annotations

import ast
import errno
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import pytest

from gr1split import outfile
from gr1split.cli import main
from gr1split.output import writers
from tests.conftest import ROOT, SPECS

SPEC = str(SPECS / "grid_5x5_n2.yaml")


def synth(run_cli, path, *more):
    return run_cli("synth", "-q", "--jobs", "1", SPEC, "-o", str(path), *more)


def strategy_ok(text: str) -> None:
    data = json.loads(text)
    assert data["format"] == "gr1split-strategy" and data["nodes"]


def assert_run_error(code, err, path, reason):
    assert code == 3, err
    assert err.strip() == f"gr1split: error: cannot write {path}: {reason}", err
    assert "Traceback" not in err


def test_new_file_is_written_whole_with_the_umask_mode(run_cli, tmp_path):
    target = tmp_path / "s.json"
    code, _, err = synth(run_cli, target)
    assert code == 0, err
    strategy_ok(target.read_text())
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]  # no temporary file left


def test_symlink_writes_its_target_and_stays_a_link(run_cli, tmp_path):
    real_folder = tmp_path / "real"
    real_folder.mkdir()
    target = real_folder / "target.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    chained = tmp_path / "chained.json"
    chained.symlink_to(link)
    code, _, err = synth(run_cli, chained)
    assert code == 0, err
    assert link.is_symlink() and chained.is_symlink()
    assert os.readlink(chained) == str(link)
    strategy_ok(target.read_text())
    assert sorted(p.name for p in real_folder.iterdir()) == ["target.json"]


def test_dangling_symlink_creates_its_target(run_cli, tmp_path):
    link = tmp_path / "link.json"
    link.symlink_to(tmp_path / "made.json")
    code, _, err = synth(run_cli, link)
    assert code == 0, err
    assert link.is_symlink()
    strategy_ok((tmp_path / "made.json").read_text())


def test_dev_null_is_written_straight_through(run_cli):
    before = os.stat("/dev/null")
    code, _, err = synth(run_cli, "/dev/null")
    assert code == 0, err
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="this system has no /dev/full")
def test_dev_full_is_exit_3_and_stays_a_device(run_cli):
    code, _, err = synth(run_cli, "/dev/full")
    assert_run_error(code, err, "/dev/full", os.strerror(errno.ENOSPC))
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_fifo_is_written_straight_through(run_cli, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()))
    reader.start()
    code, _, err = synth(run_cli, fifo)
    reader.join(timeout=60)
    assert code == 0, err
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    strategy_ok(received[0])


def test_missing_folder_is_exit_3_in_one_line(tmp_path):
    missing = tmp_path / "nonexistent" / "dir" / "s.json"
    done = subprocess.run([sys.executable, "-m", "gr1split", "synth", "-q", "--jobs", "1",
                           SPEC, "-o", str(missing)], capture_output=True, text=True)
    assert_run_error(done.returncode, done.stderr, missing, os.strerror(errno.ENOENT))
    assert done.stdout == ""


def test_a_directory_is_exit_3(tmp_path):
    with pytest.raises(outfile.OutputError, match="is a directory"):
        outfile.write_output(tmp_path, "text")


def test_existing_mode_and_owner_are_kept(run_cli, tmp_path):
    target = tmp_path / "s.json"
    target.write_text("old")
    target.chmod(0o600)
    if os.geteuid() == 0:
        os.chown(target, 65534, 65534)
    code, _, err = synth(run_cli, target)
    assert code == 0, err
    strategy_ok(target.read_text())
    assert stat.S_IMODE(target.stat().st_mode) == 0o600
    if os.geteuid() == 0:
        assert (target.stat().st_uid, target.stat().st_gid) == (65534, 65534)


def test_folder_is_fsynced_after_the_rename(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        events.append("fsync folder" if stat.S_ISDIR(os.fstat(fd).st_mode) else "fsync file")
        real_fsync(fd)

    def replace(a, b):
        events.append("rename")
        real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    outfile.write_output(tmp_path / "s.json", "text")
    assert events == ["fsync file", "rename", "fsync folder"]


def test_full_disk_during_the_write_keeps_the_old_file(run_cli, tmp_path, monkeypatch):
    target = tmp_path / "s.json"
    target.write_text("old")

    def fsync(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", fsync)
    code, _, err = synth(run_cli, target)
    assert_run_error(code, err, target, os.strerror(errno.ENOSPC))
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]


def test_error_while_producing_the_text_leaves_nothing(tmp_path):
    target = tmp_path / "s.json"
    target.write_text("old")
    with pytest.raises(RuntimeError, match="producing"), outfile.output(target) as stream:
        stream.write("half")
        raise RuntimeError("producing the text failed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]


def test_binary_output(tmp_path):
    outfile.write_output(tmp_path / "b.bin", b"\x00\x01aig")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01aig"


def mounted_tmpfs(options: str):
    """A tmpfs mounted with ``options``, where the process may mount one (root)."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root and mount(8)")
    folder = tempfile.mkdtemp()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", folder],
                          capture_output=True, text=True)
    if done.returncode != 0:
        os.rmdir(folder)
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
    try:
        yield Path(folder)
    finally:
        subprocess.run(["umount", folder], check=True)
        os.rmdir(folder)


@pytest.fixture
def small_tmpfs():
    yield from mounted_tmpfs("size=64k")


@pytest.fixture
def read_only_tmpfs():
    yield from mounted_tmpfs("ro,size=64k")


def test_real_full_disk_keeps_the_old_file(small_tmpfs):
    target = small_tmpfs / "s.json"
    target.write_text("old")
    with pytest.raises(outfile.OutputError, match="No space left on device"):
        outfile.write_output(target, "x" * 200_000)
    assert target.read_text() == "old"
    assert [p.name for p in small_tmpfs.iterdir()] == ["s.json"]


def test_read_only_file_system_is_exit_3(run_cli, read_only_tmpfs):
    target = read_only_tmpfs / "s.json"
    code, _, err = synth(run_cli, target)
    assert_run_error(code, err, target, os.strerror(errno.EROFS))


def test_read_only_folder_as_a_user(tmp_path):
    """A user who may not write the folder gets exit 3 and a message (run as nobody)."""
    if os.geteuid() != 0:
        pytest.skip("dropping privileges to nobody needs root")
    folder = Path(tempfile.mkdtemp())
    try:
        os.chmod(folder, 0o755)  # root's: nobody may enter but not write
        spec = folder / "spec.yaml"
        shutil.copy(SPEC, spec)
        os.chmod(spec, 0o644)
        target = folder / "s.json"

        def as_nobody():
            os.setgid(65534)
            os.setuid(65534)

        try:
            probe = subprocess.run([sys.executable, "-c", "import gr1split.cli"], cwd=folder,
                                   preexec_fn=as_nobody, capture_output=True, text=True)
        except OSError as exc:
            pytest.skip(f"nobody cannot run this Python ({sys.executable}): {exc.strerror}")
        if probe.returncode != 0:
            pytest.skip(f"nobody cannot import gr1split here: {probe.stderr.strip()[-200:]}")
        done = subprocess.run([sys.executable, "-m", "gr1split", "synth", "-q", "--jobs", "1",
                               str(spec), "-o", str(target)], cwd=folder, preexec_fn=as_nobody,
                              capture_output=True, text=True, env={**os.environ, "HOME": "/"})
        assert_run_error(done.returncode, done.stderr, target, os.strerror(errno.EACCES))
        assert not target.exists()
    finally:
        shutil.rmtree(folder)


# ------------------------------------------------------------------ the sweep

# The arguments that make each writing command write, SPEC and output aside.
WRITERS = {
    "synth": ["-q", "--jobs", "1", SPEC],
    "counter": ["-q", str(SPECS / "unrealizable" / "grid_5x5_n2_walled.yaml")],  # unrealizable
    "convert": ["-q", SPEC, "--to", "gr1c"],
}


def output_commands():
    """(command name, formats) of every CLI command with an -o option."""
    found = []
    for name, command in sorted(main.commands.items()):
        options = {opt: p for p in command.params for opt in p.opts}
        if "-o" not in options:
            continue
        fmt = options.get("--format")
        formats = list(fmt.type.choices) if fmt is not None else [None]
        found.append((name, formats))
    return found


def test_the_sweep_finds_the_commands():
    # The CLI spells synth's formats out (importing the writers would slow its start).
    synth_formats = list(writers.OUTPUT_FORMATS)
    assert synth_formats == ["json", "dot", "gr1c-json", "slugs-json", "bdd", "aiger"]
    assert ("synth", synth_formats) in output_commands()
    assert ("convert", [None]) in output_commands()


@pytest.fixture
def opened(monkeypatch):
    """The paths opened by gr1split.outfile.output, in order."""
    paths = []
    real = outfile.output

    def recording(path, *args, **kwargs):
        paths.append(str(path))
        return real(path, *args, **kwargs)

    monkeypatch.setattr(outfile, "output", recording)
    return paths


@pytest.mark.parametrize(("name", "formats"), output_commands())
def test_every_writing_command_and_format_goes_through_the_writer(name, formats, run_cli,
                                                                  tmp_path, opened):
    assert name in WRITERS, f"add the command {name!r} to WRITERS in {__file__}"
    for fmt in formats:
        target = tmp_path / f"out-{fmt}"
        more = ["--format", fmt] if fmt else []
        code, _, err = run_cli(name, *WRITERS[name], "-o", str(target), *more)
        assert code == 0, err
        assert opened[-1] == str(target) and target.exists(), (name, fmt)


def test_a_batchs_files_go_through_the_writer(run_cli, tmp_path, opened):
    """synth SPEC... -o DIR/ writes each strategy, and --junit its report, by the writer."""
    slugs = str(SPECS / "grid_5x5_n2.structuredslugs")
    report = tmp_path / "report.xml"
    code, _, err = run_cli("synth", "-q", "--jobs", "1", "--junit", str(report),
                           "-o", f"{tmp_path}/out/", SPEC, slugs)
    assert code == 0, err
    written = [f"{tmp_path}/out/grid_5x5_n2.yaml.json",
               f"{tmp_path}/out/grid_5x5_n2.structuredslugs.json", str(report)]
    assert opened == written
    for path in written[:2]:
        strategy_ok(Path(path).read_text())


def test_no_module_writes_a_file_by_itself():
    """Only gr1split/outfile.py opens files for writing or makes temporary files."""
    offenders = []
    for path in sorted((ROOT / "gr1split").rglob("*.py")):
        if path.name == "outfile.py" and path.parent.name == "gr1split":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                func = node.func
                name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
                if name in ("write_text", "write_bytes", "mkstemp", "NamedTemporaryFile",
                            "replace", "rename"):
                    if name in ("replace", "rename") and not (
                        isinstance(func, ast.Attribute) and getattr(func.value, "id", "") == "os"
                    ):
                        continue
                    offenders.append(f"{path.name}:{node.lineno}: {name}")
                if name == "open" and len(node.args) > 1:
                    mode = node.args[1]
                    if isinstance(mode, ast.Constant) and set(str(mode.value)) & set("wax+"):
                        offenders.append(f"{path.name}:{node.lineno}: open(..., {mode.value!r})")
    assert offenders == []


def test_a_scratch_folder_goes_with_its_files(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with outfile.scratch_folder() as folder:
        outfile.write_scratch(os.path.join(folder, "root.dddmp"), b"text")
        assert Path(folder, "root.dddmp").read_bytes() == b"text"
        assert Path(folder).parent == tmp_path
    assert list(tmp_path.iterdir()) == []


def test_a_scratch_folder_that_cannot_be_made_is_an_output_error(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "missing"))
    with pytest.raises(outfile.OutputError, match="temporary folder"):
        with outfile.scratch_folder():
            pass
