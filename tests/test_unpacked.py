"""An FMU file read and unpacked once per process (pyharness/unpacked.py), and what must not be shared."""

import os
import shutil
from pathlib import Path

import pytest

from pyharness import unpacked
from pyharness.errors import InputError
from pyharness.fmu import FMUInstance


@pytest.fixture
def integrator(test_fmus, tmp_path) -> Path:
    target = tmp_path / "Integrator.fmu"
    shutil.copy(test_fmus["Integrator"], target)
    return target


def _stepped(fmu: FMUInstance, y0: float) -> float:
    fmu.instantiate()
    fmu.setup_experiment(0.0)
    fmu._fmu.setReal([fmu.variables["y0"].vr], [y0])
    fmu.enter_initialization_mode()
    fmu.exit_initialization_mode()
    fmu._fmu.doStep(0.0, 0.1)
    return fmu._fmu.getReal([fmu.variables["y"].vr])[0]


def test_live_instances_never_share_a_directory_and_the_next_one_reuses_a_freed_one(integrator):
    first, second = FMUInstance(integrator, "a"), FMUInstance(integrator, "b")
    try:
        assert first._directory != second._directory
        assert first.model_description is second.model_description  # read once
        # each loaded its own library: the two instances' values do not mix
        assert (_stepped(first, 1.0), _stepped(second, 2.0)) == pytest.approx((1.0, 2.0))
        freed = first._directory
        first.free()
        assert Path(freed).is_dir()
        third = FMUInstance(integrator, "c")
        try:
            assert third._directory == freed
            assert _stepped(third, 3.0) == pytest.approx(3.0)  # a fresh library, from the reused files
        finally:
            third.free()
    finally:
        first.free()
        second.free()


def test_a_rebuilt_file_is_read_and_unpacked_afresh_and_its_old_copy_goes(integrator):
    fmu = FMUInstance(integrator, "a")
    old, description = fmu._directory, fmu.model_description
    fmu.free()
    stat = integrator.stat()
    os.utime(integrator, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    fmu = FMUInstance(integrator, "a")
    try:
        assert fmu._directory != old and not Path(old).exists()
        assert fmu.model_description is not description
    finally:
        fmu.free()


def test_free_without_reuse_removes_the_directory(integrator):
    fmu = FMUInstance(integrator, "a")
    directory = fmu._directory
    fmu.free(reuse=False)
    assert not Path(directory).exists()
    fmu.free()  # twice is harmless


def test_at_most_keep_idle_directories_are_kept(integrator, tmp_path, monkeypatch):
    monkeypatch.setattr(unpacked, "KEEP", 1)
    other = tmp_path / "Other.fmu"
    shutil.copy(integrator, other)
    a, b = FMUInstance(integrator, "a"), FMUInstance(other, "b")
    first, second = a._directory, b._directory
    a.free()
    b.free()  # the least recently freed goes
    assert not Path(first).exists() and Path(second).is_dir()


def test_an_unreadable_file_is_bad_input_and_not_remembered(integrator, tmp_path, test_fmus):
    broken = tmp_path / "Broken.fmu"
    broken.write_bytes(b"not a zip")
    with pytest.raises(InputError, match=r"Broken\.fmu: not a readable FMU"):
        FMUInstance(broken, "x")
    shutil.copy(test_fmus["Integrator"], broken)  # repaired, whatever its size and time
    fmu = FMUInstance(broken, "x")
    fmu.free()
