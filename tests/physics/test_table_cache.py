"""The mode-table caches heal themselves: a damaged, foreign or stale file is named and rebuilt; writes
leave no temporary files; the disk and in-process caches are bounded."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401 - registers the environments
from beam_env.envs import memory_cache as memo
from beam_env.envs.plants import build_table
from beam_env.physics import BeamParams
from beam_env.physics import table as table_module
from beam_env.physics.table import ModeTable, TableCacheWarning, clear_cache

P = BeamParams.paper()
SMALL = dict(n_modes=3, n_grid=21)


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv("BEAM_ENV_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _build(x0_range=(0.2, 0.8)) -> ModeTable:
    return ModeTable.build(P, "support", x0_range, **SMALL)


def _same(a: ModeTable, b: ModeTable) -> bool:
    return all(np.array_equal(getattr(a, n), getattr(b, n)) for n in ModeTable._ARRAYS)


def _no_warning_build() -> ModeTable:
    with warnings.catch_warnings():
        warnings.simplefilter("error", TableCacheWarning)
        return _build()


def test_a_damaged_file_is_named_and_rebuilt(cache: Path) -> None:
    fresh = ModeTable.build(P, "support", (0.2, 0.8), use_cache=False, **SMALL)
    assert _same(_no_warning_build(), fresh)
    (path,) = cache.glob("table-*.npz")
    good = path.read_bytes()
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x01
    for bad, why in [
        (b"", "damaged file"),
        (good[: len(good) // 2], "damaged file"),
        (good[:-10], "damaged file"),
        (bytes(flipped), "damaged file"),
    ]:
        path.write_bytes(bad)
        with pytest.warns(TableCacheWarning, match=rf"{path.name}: {why}.*rebuilt"):
            table = _build()
        assert _same(table, fresh)
        assert _same(_no_warning_build(), fresh)  # the file was replaced by a good one
    assert not list(cache.glob(".*tmp*"))


def test_a_foreign_or_stale_file_is_named_and_rebuilt(cache: Path) -> None:
    _no_warning_build()
    other = ModeTable.build(P, "support", (0.3, 0.7), **SMALL)
    paths = sorted(cache.glob("table-*.npz"), key=lambda p: p.stat().st_mtime)
    assert len(paths) == 2
    mine, theirs = paths
    mine.write_bytes(theirs.read_bytes())  # another table under this table's name
    with pytest.warns(TableCacheWarning, match=rf"{mine.name}: foreign file"):
        table = _build()
    assert table.x0[0] == 0.2 and other.x0[0] == 0.3
    with np.load(mine) as data:  # a file of the old format: no key, no checksum
        arrays = {n: data[n] for n in ModeTable._ARRAYS}
    np.savez(mine, **arrays)
    with pytest.warns(TableCacheWarning, match=rf"{mine.name}: stale file"):
        _build()
    _no_warning_build()


def test_a_failed_write_leaves_no_temporary_file(cache: Path, monkeypatch) -> None:
    def full_disk(handle, **arrays):
        handle.write(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(table_module.np, "savez", full_disk)
    with pytest.warns(TableCacheWarning, match="cannot write the mode table cache.*No space left"):
        table = _build()
    assert table.x0.size == SMALL["n_grid"]
    assert list(cache.iterdir()) == []


def test_the_disk_cache_is_bounded(cache: Path, monkeypatch) -> None:
    _build((0.2, 0.8))
    size = next(cache.glob("table-*.npz")).stat().st_size
    monkeypatch.setenv("BEAM_ENV_CACHE_MAX_MB", str(2.5 * size / 1e6))
    for lo in (0.21, 0.22, 0.23):
        ModeTable.build(P, "support", (lo, 0.8), **SMALL)
    files = list(cache.glob("table-*.npz"))
    assert len(files) == 2 and sum(f.stat().st_size for f in files) <= 2.5 * size
    assert clear_cache() == 2 and not list(cache.glob("table-*.npz"))
    monkeypatch.setenv("BEAM_ENV_CACHE_MAX_MB", "lots")
    with pytest.raises(ValueError, match="BEAM_ENV_CACHE_MAX_MB must be a number"):
        _build()


def test_gym_make_heals_a_truncated_cache_file(cache: Path) -> None:
    """The issue's reproduction: make the env, truncate the file it wrote, make it again."""
    kwargs = dict(scenario="paper-fig5", n_grid=31, n_modes=3)
    build_table.cache_clear()
    gym.make("beam_env/MovableSupportBeam-v0", **kwargs).close()
    files = list(cache.glob("table-*.npz"))
    assert files
    for f in files:
        f.write_bytes(f.read_bytes()[:100])
    build_table.cache_clear()
    with pytest.warns(TableCacheWarning, match="damaged file"):
        env = gym.make("beam_env/MovableSupportBeam-v0", **kwargs)
    obs, _ = env.reset(seed=0)
    assert np.isfinite(obs).all()
    env.close()


def test_the_in_process_cache_is_bounded_in_bytes(cache: Path, monkeypatch) -> None:
    memo.clear_memory_cache()
    one = memo.nbytes_of(build_table(P, "support", (0.2, 0.8), 3, 21))
    assert one > 0 and memo.cache_bytes() == one
    monkeypatch.setenv("BEAM_ENV_MEMORY_CACHE_MB", str(2.5 * one / 1e6))
    for lo in (0.21, 0.22, 0.23, 0.24):
        build_table(P, "support", (lo, 0.8), 3, 21)
    assert memo.cache_bytes() <= 2.5 * one
    memo.clear_memory_cache()
    assert memo.cache_bytes() == 0
