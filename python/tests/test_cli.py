"""contact_rs.cli: the argparse types the example programs, benches and scripts share."""

from __future__ import annotations

import argparse
import doctest

import contact_rs.cli as cli
import pytest


def test_at_least_takes_integers_from_its_bound() -> None:
    assert cli.at_least(1)("1") == 1
    assert cli.at_least(-3)("-3") == -3
    for text, message in [("0", "0 is less than 1"), ("x", "'x' is not an integer")]:
        with pytest.raises(argparse.ArgumentTypeError, match=message):
            cli.at_least(1)(text)
    with pytest.raises(argparse.ArgumentTypeError):
        cli.at_least(1)("1.5")


@pytest.mark.parametrize("text", ["0", "-1", "nan", "inf", "-inf", "x", ""])
def test_positive_seconds_refuses_what_is_not_a_duration(text: str) -> None:
    with pytest.raises(argparse.ArgumentTypeError):
        cli.positive_seconds(text)


def test_positive_seconds_takes_any_positive_finite_number() -> None:
    assert cli.positive_seconds("1e-9") == 1e-9
    assert cli.positive_seconds("3") == 3.0


def test_list_of_reads_each_value_with_its_item_type() -> None:
    workers = cli.list_of(cli.at_least(1))
    assert workers("1") == [1]
    assert workers("1, 2,8") == [1, 2, 8]
    assert cli.list_of(cli.positive_seconds)("0.5,2") == [0.5, 2.0]
    for text, message in [
        ("0,2", "'0,2': 0 is less than 1"),
        ("1,x", "'1,x': 'x' is not an integer"),
        ("", "not a comma-separated list"),
        ("1,,2", "not a comma-separated list"),
        ("1,", "not a comma-separated list"),
    ]:
        with pytest.raises(argparse.ArgumentTypeError, match=message):
            workers(text)


def test_argparse_names_the_flag_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=cli.at_least(2))
    ap.add_argument("--workers", type=cli.list_of(cli.at_least(1)), default="1,2")
    assert ap.parse_args([]).workers == [1, 2]  # a string default goes through the type
    with pytest.raises(SystemExit) as e:
        ap.parse_args(["--n", "1"])
    assert e.value.code == 2
    assert "argument --n: 1 is less than 2" in capsys.readouterr().err


def test_the_module_examples_hold() -> None:
    failed, tried = doctest.testmod(cli)
    assert tried > 0 and failed == 0
