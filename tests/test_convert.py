"""``gr1split convert``: the same game in another format.

Round trips A -> B -> A keep the verdict (both init modes) and the strategy
(the explicit automaton, node for node) on random specs and on the native
and corpus specs; what a target cannot say is expanded exactly or refused
with exit 2 naming the formula.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

import gr1split
from gr1split.lang.loader import load_spec, parse_spec
from gr1split.lang.write_spec import MAX_TERMS, write_spec
from tests import randspec
from tests.conftest import CONFORMANCE
from tests.test_errors import assert_error_at, input_error, write
from tests.test_native_formats import NATIVE

INITS = ("forall-exists", "all")
ROUND_TRIP = settings(max_examples=25, deadline=None,
                      suppress_health_check=[HealthCheck.too_slow])


def fingerprint(spec) -> list:
    """Per init mode: the verdict, and the automaton (states, memory, successors, initial)."""
    out = []
    for init in INITS:
        result = gr1split.synthesize(spec, init=init, method="monolithic", jobs=1)
        auto = result.automaton
        out.append(None if auto is None else (auto.states, auto.memory, auto.next, auto.initial))
        out.append(gr1split.check(spec, init=init, jobs=1).realizable)
    return out


def through(spec, target: str):
    return parse_spec(write_spec(spec, target), target, f"<{target}>")


@ROUND_TRIP
@given(randspec.specs(allow_negative=False))
def test_random_yaml_through_gr1c_and_back(random_spec):
    spec = parse_spec(random_spec.yaml(), "yaml")
    there = through(spec, "gr1c")
    back = through(there, "yaml")
    assert fingerprint(spec) == fingerprint(there) == fingerprint(back)
    assert list(back.variables) == list(spec.variables)


@ROUND_TRIP
@given(randspec.specs(transition_goals=True))
def test_random_yaml_through_slugs_and_back(random_spec):
    spec = parse_spec(random_spec.yaml(), "yaml")
    there = through(spec, "slugs")
    back = through(there, "yaml")
    assert fingerprint(spec) == fingerprint(there) == fingerprint(back)
    assert [v.domain for v in back.variables.values()] == [
        v.domain for v in spec.variables.values()]


CORPUS = Path(__file__).resolve().parent / "corpus"


def native_files() -> list[Path]:
    """The corpus's and the conformance suite's gr1c and slugsin files."""
    found = sorted([*CORPUS.glob("*.spc"), *CORPUS.glob("*.slugsin")])
    if NATIVE.is_dir():
        found += sorted(p for p in NATIVE.glob("*/*") if p.suffix != ".tsv")
    return found


@pytest.mark.parametrize("path", native_files(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_native_round_trip(path):
    """gr1c -> yaml -> gr1c; slugsin -> yaml -> slugs (no slugsin writer): same game."""
    spec = load_spec(path)
    as_yaml = through(spec, "yaml")
    again = through(as_yaml, "gr1c" if path.suffix == ".spc" else "slugs")
    assert fingerprint(spec) == fingerprint(as_yaml) == fingerprint(again)


CONFORMANCE_FILES = sorted(
    p for folder in ("gr1c", "probes") for p in (CONFORMANCE / folder).glob("*")
    if p.suffix in (".yaml", ".structuredslugs")
) if CONFORMANCE.is_dir() else []


@pytest.mark.conformance
def test_conformance_specs_through_gr1c_or_slugs():
    """Each conformance spec keeps its verdicts through gr1c (or slugs, where gr1c
    cannot say it: transition goals, negative ranges) and back."""
    through_gr1c = 0
    for path in CONFORMANCE_FILES:
        spec = load_spec(path)
        try:
            target = "gr1c"
            there = through(spec, target)
            through_gr1c += 1
        except gr1split.SpecError:
            target = "slugs"
            there = through(spec, target)
        back = through(there, "yaml" if path.suffix == ".structuredslugs" else "slugs")
        for init in INITS:
            expected = gr1split.check(spec, init=init, jobs=1).realizable
            for other in (there, back):
                assert gr1split.check(other, init=init, jobs=1).realizable == expected, (
                    path, target, init)
    assert through_gr1c >= 10


# ---- what gr1c cannot say ------------------------------------------------------------


def spec_of(text: str):
    return parse_spec(text, "yaml")


def test_comparisons_and_xor_are_spelled_out_for_gr1c():
    spec = spec_of(
        'env_vars: {a: "0..3", e: bool}\nsys_vars: {b: "1..3", s: bool}\n'
        "sys_safety: [\"a + b' = 4 | (s ^ e')\", \"2 < b'\", \"b' - 1 != a\"]\n"
        "sys_prog: [\"b = 3 & s\"]\n"
    )
    text = write_spec(spec, "gr1c")
    assert "SYS: b [0,3] s;" in text and "(b >= 1)" in text and "(b' >= 1)" in text
    assert "!(s <-> e')" in text and "(b' > 2)" in text
    assert fingerprint(parse_spec(text, "gr1c")) == fingerprint(spec)


def test_too_large_expansion_is_refused(run_cli, tmp_path):
    path = write(tmp_path, "big.yaml",
                 'env_vars: {a: "0..999"}\nsys_vars: {b: "0..999"}\n'
                 "sys_safety:\n  - \"b' = a'\"\n")
    err = input_error(run_cli, "convert", str(path), "--to", "gr1c")
    assert_error_at(err, path, 4, 6, "compares a variable only with a number",
                    f"1000000 terms, more than {MAX_TERMS}")
    code, out, _ = run_cli("convert", str(path), "--to", "slugs")
    assert code == 0 and "(b' = a')" in out


@pytest.mark.parametrize(("yaml_text", "line", "column", "fragment"), [
    ('env_vars: {}\nsys_vars:\n  n: "-1..2"\n', 3, 3, "negative value"),
    ('env_vars: {}\nsys_vars: {y: bool}\nsys_prog: ["y\' ^ y"]\n', 3, 13, "primes a variable"),
    ('env_vars: {}\nsys_vars: {"True": bool}\n', 2, 12, "gr1c's constant"),
])
def test_what_gr1c_cannot_say(run_cli, tmp_path, yaml_text, line, column, fragment):
    path = write(tmp_path, "spec.yaml", yaml_text)
    err = input_error(run_cli, "convert", str(path), "--to", "gr1c")
    assert_error_at(err, path, line, column, fragment)


def test_slugsin_bits_become_ranges():
    spec = parse_spec("[INPUT]\nn@0.2.6\nn@1\nn@2\n[SYS_TRANS]\n| n@0.2.6 n@2'\n", "slugsin")
    formula = write_spec(spec, "yaml").splitlines()[-3]
    # bit 0 of n - 2: n in {3, 5}; bit 2: n - 2 >= 4, so n = 6
    assert formula == "  - \"(((n = 3) | (n = 5)) | (n' = 6))\""
    text = write_spec(spec, "gr1c")
    assert fingerprint(parse_spec(text, "gr1c")) == fingerprint(spec)


def test_bit_of_a_huge_range_is_refused():
    spec = parse_spec("[INPUT]\n" + "n@0.0.100000\n" + "".join(
        f"n@{i}\n" for i in range(1, 17)) + "[ENV_TRANS]\nn@0.0.100000'\n", "slugsin")
    with pytest.raises(gr1split.SpecError, match="separate ranges of values"):
        write_spec(spec, "yaml")


def test_cli_target_from_extension_or_told(run_cli, tmp_path):
    source = CORPUS / "counter_layout.spc"
    out = tmp_path / "counter.yaml"
    assert run_cli("convert", "-q", str(source), "-o", str(out))[0] == 0
    assert fingerprint(load_spec(out)) == fingerprint(load_spec(source))
    err = input_error(run_cli, "convert", str(source))
    assert "say which format to write with --to" in err
