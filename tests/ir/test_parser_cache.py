"""The predicate parser's caches: lark's LALR tables in a private per-user directory (else
none), and parsed ASTs by predicate text."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ir.predicate import PredicateSyntaxError, parse
from ir.predicate import parser as P


@pytest.fixture
def fresh_parser():
    P._parser.cache_clear()
    P._syntax.cache_clear()
    yield
    P._parser.cache_clear()
    P._syntax.cache_clear()


def test_lark_tables_are_cached_in_a_private_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                       fresh_parser: None) -> None:
    d = tmp_path / "cache"
    monkeypatch.setenv("LABGUARD_CACHE_DIR", str(d))
    where = P._cache_file()
    assert isinstance(where, str) and Path(where).parent == d and (d.stat().st_mode & 0o777) == 0o700
    first = parse("dest.volume_ml <= 10 and not hotplate.on")
    assert Path(where).is_file()
    P._parser.cache_clear()
    P._syntax.cache_clear()
    assert parse("dest.volume_ml <= 10 and not hotplate.on") == first  # tables loaded from the file


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX ownership checks")
def test_no_cache_where_others_could_write(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LABGUARD_CACHE_DIR", "")
    assert P._cache_file() is False
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    monkeypatch.setenv("LABGUARD_CACHE_DIR", str(shared))
    assert P._cache_file() is False
    private = tmp_path / "private"
    private.mkdir(mode=0o700)
    (private / f"predicate-grammar-lark{P.lark_version}.lalr").write_bytes(b"x")
    (private / f"predicate-grammar-lark{P.lark_version}.lalr").chmod(0o666)
    monkeypatch.setenv("LABGUARD_CACHE_DIR", str(private))
    assert P._cache_file() is False  # a world-writable cache file is not read
    monkeypatch.setenv("LABGUARD_CACHE_DIR", str(tmp_path / "a-file"))
    (tmp_path / "a-file").write_text("")
    assert P._cache_file() is False  # not a directory: uncached, no error


def test_parse_cache_shares_asts_and_not_errors(fresh_parser: None) -> None:
    a = parse("dest.fill_fraction <= 0.9")
    assert parse("dest.fill_fraction <= 0.9") is a
    for _ in range(2):
        with pytest.raises(PredicateSyntaxError):
            parse("dest.fill_fraction <=")
    with pytest.raises(PredicateSyntaxError):
        parse(["not", "text"])  # type: ignore[arg-type]
