"""CLI manners (issue 15): bare ``railnoise`` prints usage, every ``--help`` has a description
and an example, every option has help text, the receptance table says when it subsamples, and
one-third-octave bands are labelled by their nominal names (31.5, not 32)."""
from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest

from railnoise_app.cli import RECEPTANCE_TABLE_ROWS, build_parser, main
from railnoise_app.physics.bands import band_label, nominal_frequency, third_octave_bands


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(action.choices)


COMMANDS = sorted(subcommands(build_parser()))


def test_every_command_is_listed():
    assert {"config", "receptance", "simulate", "noise", "passby", "serve", "sweep", "auralise",
            "wheel-modes"} <= set(COMMANDS)


def test_bare_railnoise_prints_usage_and_exits_2(capsys):
    code, out, err = run(capsys)
    assert code == 2 and out == ""  # a usage error (argparse's status): stdout stays clean
    assert err.startswith("usage: railnoise")
    for name in COMMANDS:
        assert name in err
    assert "examples:" in err and "--help" in err


def test_bare_railnoise_in_a_real_process():
    out = subprocess.run([sys.executable, "-m", "railnoise_app.cli"], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith("usage: railnoise") and "Traceback" not in out.stderr


def test_top_level_help_is_exit_0(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    out, _ = capsys.readouterr()
    assert exc.value.code == 0 and out.startswith("usage: railnoise") and "wheel-modes" in out


@pytest.mark.parametrize("name", COMMANDS)
def test_help_has_description_and_example(capsys, name):
    sub = subcommands(build_parser())[name]
    assert sub.description and len(sub.description) > 30
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    out, _ = capsys.readouterr()
    assert exc.value.code == 0
    first = sub.description.splitlines()[0]
    assert first in out  # shown, with its own line breaks kept
    examples = out.split("examples:\n", 1)[1].splitlines()
    cmds = [ln.strip() for ln in examples if ln.strip()]
    assert cmds and all(c.startswith(f"railnoise {name}") for c in cmds)


def test_help_examples_parse():
    """Every example line of every --help is accepted by the parser (no stale option names)."""
    parser = build_parser()
    for name, sub in subcommands(parser).items():
        for line in sub.epilog.split("examples:\n", 1)[1].splitlines():
            words = line.split("(")[0].split(">")[0].split()
            assert words[:2] == ["railnoise", name], line
            args = parser.parse_args(words[1:])
            assert args.command == name


def _all_parsers(parser):
    yield "railnoise", parser
    for name, sub in subcommands(parser).items():
        yield name, sub


def test_every_option_has_help():
    missing = []
    for name, p in _all_parsers(build_parser()):
        for action in p._actions:
            text = action.help
            if text is None or text is argparse.SUPPRESS or not str(text).strip():
                missing.append(f"{name} {'/'.join(action.option_strings) or action.dest}")
        p.format_help()  # every help string formats ('%' escaped)
    assert not missing, "options without help text: " + ", ".join(missing)


def test_the_walk_finds_an_option_without_help():
    p = argparse.ArgumentParser()
    p.add_argument("--x")
    assert [a.dest for a in p._actions if a.help is None] == ["x"]


def test_receptance_table_says_when_it_subsamples(capsys):
    n = 3 * RECEPTANCE_TABLE_ROWS
    code, out, err = run(capsys, "receptance", "--positions", "0", "--n", str(n))
    assert code == 0
    assert f"shows {RECEPTANCE_TABLE_ROWS} of the {n} frequencies" in err
    assert err.startswith("railnoise: note:") and "--format json" in err
    assert len(out.strip().splitlines()) == 1 + RECEPTANCE_TABLE_ROWS  # header + rows
    # all rows shown: no note
    code, out, err = run(capsys, "receptance", "--positions", "0", "--n", str(RECEPTANCE_TABLE_ROWS))
    assert code == 0 and "note" not in err and len(out.strip().splitlines()) == 1 + RECEPTANCE_TABLE_ROWS
    # the JSON carries every frequency: nothing is subsampled, nothing to say
    code, out, err = run(capsys, "receptance", "--positions", "0", "--n", str(n), "--format", "json")
    d = json.loads(out)
    assert code == 0 and len(d["frequency_hz"]) == n and "note" not in err
    assert not any("subsampl" in w or "shows" in w for w in d["warnings"])


IEC_NOMINAL = ["20", "25", "31.5", "40", "50", "63", "80", "100", "125", "160", "200", "250", "315",
               "400", "500", "630", "800", "1000", "1250", "1600", "2000", "2500", "3150", "4000",
               "5000", "6300", "8000", "10000", "12500", "16000", "20000"]


def test_band_label_is_the_iec_nominal_name():
    b = third_octave_bands(20.0, 20000.0)
    assert [band_label(f) for f in b.centre_hz] == IEC_NOMINAL  # exact centres
    assert [band_label(f) for f in b.nominal_hz] == IEC_NOMINAL  # nominal centres
    assert band_label(31.62) == "31.5" and band_label(12.5) == "12.5" and band_label(10) == "10"
    assert band_label(float(nominal_frequency(-45))) == "0.0315"  # spatial bands, c/m
    for bad in (0.0, -31.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="centre_hz"):
            band_label(bad)


def test_simulate_table_labels_bands_by_nominal_name(capsys):
    code, out, _ = run(capsys, "simulate", "--duration", "0.1")
    assert code == 0
    lines = out.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("band [Hz]")) + 1
    labels = [ln.split()[0] for ln in lines[start:]]
    assert labels[:4] == ["20", "25", "31.5", "40"] and "3150" in labels and "32" not in labels
