"""Start-up: the stale-kernel check (luxel._jitcache)."""

import os

import pytest

from luxel import _jitcache


# ------------------------------------------------------------ the stale-kernel check

@pytest.fixture
def package(tmp_path, monkeypatch):
    """A stand-in package folder with two sources and two cache files, and a stamp."""
    root = tmp_path / "pkg"
    (root / "sub" / "__pycache__").mkdir(parents=True)
    (root / "__pycache__").mkdir()
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    monkeypatch.setattr(_jitcache, "PACKAGE", root)
    monkeypatch.setattr(_jitcache, "STAMP", root / "__pycache__" / "luxel-kernels.stamp")
    _jitcache.invalidate_stale_kernels()
    for cached in ("__pycache__/a.f-1.py311.nbi", "sub/__pycache__/b.g-1.py311.1.nbc"):
        (root / cached).write_bytes(b"kernel")
    return root


def cache_files(root):
    return sorted(p.name for p in root.rglob("*.nb[ic]"))


def test_unchanged_sources_keep_the_cache_without_reading_them(package, monkeypatch):
    def read_everything(*args):
        raise AssertionError("the sources were hashed although nothing changed")

    monkeypatch.setattr(_jitcache, "source_hash", read_everything)
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2


def test_an_edit_anywhere_deletes_every_cache_file(package):
    (package / "sub" / "b.py").write_text("y = 3\n")  # same size, other text
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []


def test_an_edit_that_keeps_the_mtime_is_found_by_the_size(package):
    st = os.stat(package / "a.py")
    (package / "a.py").write_text("x = 12345\n")
    os.utime(package / "a.py", ns=(st.st_atime_ns, st.st_mtime_ns))  # size still differs
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []


def test_new_and_removed_sources_count_as_edits(package):
    (package / "sub" / "c.py").write_text("")
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []
    (package / "__pycache__" / "a.f-1.py311.nbi").write_bytes(b"kernel")
    (package / "sub" / "c.py").unlink()
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []


def test_a_touch_without_an_edit_keeps_the_cache_and_refreshes_the_stamp(package, monkeypatch):
    st = os.stat(package / "a.py")
    os.utime(package / "a.py", ns=(st.st_atime_ns, st.st_mtime_ns + 5_000_000_000))
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2
    monkeypatch.setattr(_jitcache, "source_hash", lambda *a: pytest.fail("hashed again"))
    _jitcache.invalidate_stale_kernels()  # the new fingerprint is in the stamp now


def test_a_stamp_of_the_old_format_is_honoured(package):
    _jitcache.STAMP.write_text(_jitcache.source_hash())  # before: the content hash alone
    _jitcache.invalidate_stale_kernels()
    assert len(cache_files(package)) == 2
    assert _jitcache.STAMP.read_text().split()[1] == _jitcache.source_hash()


def test_a_missing_stamp_deletes_the_cache(package):
    _jitcache.STAMP.unlink()
    _jitcache.invalidate_stale_kernels()
    assert cache_files(package) == []
    assert _jitcache.STAMP.exists()


def test_the_real_stamp_matches_the_installed_sources():
    files = _jitcache.source_files()
    assert "__init__.py" in files and "raster/pipeline.py" in files
    assert not any("__pycache__" in f for f in files)
    try:
        recorded = _jitcache.STAMP.read_text().split()
    except OSError:
        pytest.skip("read-only package: no stamp")
    assert recorded == [_jitcache.source_fingerprint(files), _jitcache.source_hash(files)]
