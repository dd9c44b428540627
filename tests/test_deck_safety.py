"""No user string reaches a deck unless it passes a strict whitelist; numbers stay numbers."""

from __future__ import annotations

import math

import pytest

from slitflow.cli import main
from slitflow.prepare import deck, prepare
from slitflow.study.load import resolve


@pytest.mark.parametrize("value", ["shell rm -rf /", "a b", "x;y", '"quoted"', "${var}",
                                   "$(v_x)", "../escape", "name\nshell ls", "", "&", "#c"])
def test_word_filter_refuses_anything_but_a_plain_word(value):
    with pytest.raises(deck.DeckValueError):
        deck.word(value)


@pytest.mark.parametrize("value", ["1.0", None, True, math.nan, math.inf, [1.0], "1e6"])
def test_num_filter_refuses_non_numbers(value):
    with pytest.raises(deck.DeckValueError):
        deck.num(value)


def test_num_renders_floats_exactly():
    assert float(deck.num(2.0 / 7.0)) == 2.0 / 7.0
    assert deck.num(7640) == "7640"


def test_a_bare_string_in_a_template_is_refused(tmp_path):
    (tmp_path / "t.j2").write_text("print {{ s }}\n")
    with pytest.raises(deck.DeckValueError):
        deck.render("t.j2", {"s": "hi; shell touch /tmp/pwned"}, root=tmp_path)
    assert deck.render("t.j2", {"s": 1.5}, root=tmp_path) == "print 1.5\n"


def test_trusted_strings_still_cannot_carry_separators():
    with pytest.raises(deck.DeckValueError):
        deck.trusted("model hooke ; shell ls")
    assert deck.trusted("model hooke/stiffness tangential history") == \
        "model hooke/stiffness tangential history"


def test_undefined_names_fail(tmp_path):
    (tmp_path / "t.j2").write_text("run {{ steps }}\n")
    with pytest.raises(Exception, match="steps"):
        deck.render("t.j2", {}, root=tmp_path)


def test_free_text_of_the_study_never_reaches_the_deck(tmp_path):
    evil = "shell touch PWNED"
    study = resolve(f'[study]\nname = "safe"\ndescription = "{evil}"\n'
                    '[sweep]\nslopes = [30.0]\nslit_over_r = [4.0]\n'
                    '[particles]\ncount = 100\n[geometry]\nblock_length = 1.0\n'
                    'block_width = 1.0\nblock_height = 1.0\nblock_front = 4.0\n')
    res = prepare(study, tmp_path / "out")
    for cf in res.cases:
        for name in ("in.slitflow", "in.resume"):
            text = cf.files[name].decode()
            assert evil not in text and "shell" not in text


def test_a_command_in_a_choice_field_is_rejected(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text('[contact]\nrolling = "cdt\\nshell touch PWNED"\n')
    assert main(["prepare", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "contact.rolling" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
