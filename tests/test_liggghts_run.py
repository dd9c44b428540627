"""``slitflow.liggghts.run``: the one blocking way slitflow starts LIGGGHTS, on real decks."""

from __future__ import annotations

import pytest

from slitflow import liggghts
from slitflow.errors import SlitflowError
from slitflow.prepare import deck

pytestmark = pytest.mark.liggghts


def _deck(tmp_path, body: str) -> str:
    (tmp_path / "in.t").write_text(deck.render("partials/header.j2", {"atom_sort": "off"}) + body)
    return "in.t"


def test_output_goes_to_a_file_and_is_returned(tmp_path, has_liggghts):
    name = _deck(tmp_path, 'variable a equal 2*3\nprint "VALUE ${a}"\n')
    text = liggghts.run(name, tmp_path, log="log.t", output="out.t", variables={"x": 1},
                        timeout=60)
    assert "VALUE 6" in text
    assert (tmp_path / "out.t").read_text() == text
    assert "VALUE 6" in (tmp_path / "log.t").read_text()


def test_a_refused_deck_raises_with_its_first_error_line(tmp_path, has_liggghts):
    name = _deck(tmp_path, "region box block 0 1 0 1 0 1 units box\nno_such_command 1\n")
    with pytest.raises(liggghts.LiggghtsError) as info:
        liggghts.run(name, tmp_path, timeout=60)
    assert isinstance(info.value, SlitflowError)
    assert "ERROR" in str(info.value) and "no_such_command" in str(info.value)
    assert "exit code" in str(info.value).splitlines()[0]


def test_a_run_past_its_timeout_is_stopped(tmp_path, has_liggghts):
    name = _deck(tmp_path, "label again\njump SELF again\n")
    with pytest.raises(liggghts.LiggghtsError, match="no end after 2 s"):
        liggghts.run(name, tmp_path, timeout=2)


def test_a_missing_binary_is_a_liggghts_error(tmp_path, monkeypatch):
    monkeypatch.setenv(liggghts.BINARY_ENV, str(tmp_path / "no-liggghts"))
    assert not liggghts.available()
    with pytest.raises(liggghts.LiggghtsError, match="liggghts not found"):
        liggghts.run("in.t", tmp_path)
