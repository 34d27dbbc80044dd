"""Input errors of the gr1c and slugsin readers: file:line:column, exit 2, no traceback.

Each case writes a spec, runs ``gr1split check`` on it, and checks the place
(1-based line and column) and the message, as tests/test_errors.py does for
YAML and structured slugs.
"""

from __future__ import annotations

import pytest

from tests.test_errors import assert_error_at, input_error, write

GR1C_HEAD = "ENV: a b;\nSYS: y [0,3] z;\n"  # lines 1-2; a case starts on line 3

GR1C = [
    # text after the head, line, column, fragments
    ("SYS: w [1,3];", 3, 8, ["ranges are [0,n]", "lower bound of 'w' must be 0"]),
    ("SYSINIT: y = a;", 3, 14, ["compares a variable only with a number", "'a'"]),
    ("SYSINIT: 3 = y;", 3, 10, ["variable first"]),
    ("SYSINIT: z';", 3, 11, ["primed variable is allowed only in ENVTRANS and SYSTRANS"]),
    ("SYSGOAL: []<> z';", 3, 16, ["primed variable is allowed only"]),
    ("SYSTRANS: z';", 3, 11, ["expected '[]' before each formula", "'z'"]),
    ("SYSGOAL: [] z;", 3, 10, ["expected '[]<>' before each formula", "'[]'"]),
    ("SYSTRANS: [] a &\n[] b;", 4, 1, ["temporal operator '[]' inside a formula"]),
    ("SYSTRANS: [](a & <> b);", 3, 18, ["temporal operator '<>'"]),
    ("ENVINIT: a;\nENVINIT: b;", 4, 1, ["duplicate ENVINIT:", "3:1"]),
    ("SYSINIT: z; SYSGOAL: []<>z;", 3, 13, ["section keyword SYSGOAL:", "start of a line"]),
    ("SYSINIT: y = 1.5;", 3, 14, ["'1.5' is not an integer"]),
    ("SYSINIT: (a | z;", 3, 16, ["unbalanced '(' at column 10", "found ';'"]),
    ("SYSINIT: a", 3, 11, ["expected ';' to end the SYSINIT: section", "end of the file"]),
    ("SYSINIT: a $ z;", 3, 12, ["unexpected character '$'"]),
    ("SYSINIT: a & q;", 3, 14, ["unknown name 'q'"]),
    ("SYSINIT: y;", 3, 10, ["integer term, not a condition"]),
    ("ENVINIT: z;", 3, 10, ["env_init may not read system variables", "'z'"]),
    ("ENVTRANS: [] z';", 3, 14, ["env_safety may not prime system variables"]),
    ("SYS: True;", 3, 6, ["'True' is a constant"]),
    ("SYS: a;", 3, 6, ["'a' is declared twice"]),
    ("foo;", 3, 1, ["expected a section such as ENV:", "'foo'"]),
    ("SYSTRAN: [] a;", 3, 1, ["unknown section keyword 'SYSTRAN:'", "SYSTRANS:"]),
    ("SYSINIT: a & foo: b;", 3, 17, ["unexpected character ':'"]),
    ("SYS: w [x,3];", 3, 9, ["expected the lower bound 0 (a number), found 'x'"]),
    ("SYSINIT: a & ;", 3, 14, ["expected a formula, found ';'"]),
    ("SYSINIT: a | G;", 3, 14, ["unknown name 'G'", "temporal operators are not allowed"]),
]


@pytest.mark.parametrize(("body", "line", "column", "fragments"), GR1C,
                         ids=[c[0] for c in GR1C])
def test_gr1c_error(run_cli, tmp_path, body, line, column, fragments):
    path = write(tmp_path, "spec.spc", GR1C_HEAD + body + "\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, line, column, *fragments)


def test_gr1c_empty_file(run_cli, tmp_path):
    path = write(tmp_path, "spec.spc", "# nothing but a comment\n")
    assert_error_at(input_error(run_cli, "check", str(path)), path, 1, 1, "empty spec")


SLUGSIN_HEAD = "[INPUT]\na\n[OUTPUT]\nb\nn@0.0.5\nn@1\nn@2\n"  # lines 1-7

SLUGSIN = [
    ("[FOO]", 8, 1, ["unknown section [FOO]"]),
    ("[SYS_TRANS]\n& a", 9, 4, ["premature end of line", "'&' at column 1 needs 2 operands"]),
    ("[SYS_TRANS]\n| a b' a", 9, 8, ["stray text after a complete formula", "'a'"]),
    ("[SYS_TRANS]\n  ? 0", 9, 3, ["outside any '$' buffer"]),
    ("[SYS_TRANS]\n$ 2 a ? 1", 9, 7, ["'? 1' recalls an element", "not stored yet"]),
    ("[SYS_TRANS]\n$ 0", 9, 1, ["'$ 0' holds no formula"]),
    ("[SYS_TRANS]\n$ x a", 9, 1, ["'$' must be followed by a number", "'x'"]),
    ("[SYS_TRANS]\n?1", 9, 1, ["unknown variable '?1'"]),
    ("[SYS_TRANS]\n& a c", 9, 5, ["unknown variable 'c'"]),
    ("[SYS_TRANS]\n& a a''", 9, 5, ["unknown variable \"a''\""]),
    ("[ENV_INIT]\n| a b", 9, 5, ["env_init may not read system variables"]),
    ("[ENV_TRANS]\n| a b'", 9, 5, ["env_safety may not prime system variables"]),
    ("[ENV_INIT]\na'", 9, 1, ["env_init may not prime variables"]),
    ("[INPUT]\nm@1", 9, 1, ["bit 1 of 'm' without its first bit"]),
    ("[INPUT]\nm@0.0.5\nm@1", 9, 1, ["'m' in 0..5 needs 3 bits", "m@2 is not declared"]),
    ("[OUTPUT]\nn@3", 9, 1, ["bit 3 of 'n' is past the 3 bits of 0..5"]),
    ("[INPUT]\nn@2", 9, 1, ["bit 2 of 'n' is declared twice or in the other variable"]),
    ("[INPUT]\nm@0.4.4", 9, 1, ["declares the range 4..4, which needs no bit"]),
    ("[OUTPUT]\na", 9, 1, ["'a' is declared twice"]),
    ("[OUTPUT]\nn@0.0.5", 9, 1, ["the first bit of 'n' is declared twice", "spec.slugsin:5:1"]),
]


@pytest.mark.parametrize(("body", "line", "column", "fragments"), SLUGSIN,
                         ids=[c[0] for c in SLUGSIN])
def test_slugsin_error(run_cli, tmp_path, body, line, column, fragments):
    path = write(tmp_path, "spec.slugsin", SLUGSIN_HEAD + body + "\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, line, column, *fragments)


def test_slugsin_empty_file(run_cli, tmp_path):
    path = write(tmp_path, "spec.slugsin", "# nothing but a comment\n")
    assert_error_at(input_error(run_cli, "check", str(path)), path, 1, 1, "empty spec")


def test_slugsin_text_before_a_section(run_cli, tmp_path):
    path = write(tmp_path, "spec.slugsin", "# comment\n  a\n[INPUT]\na\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 2, 3, "text before the first section header")


def test_from_stdin_with_spec_format(run_cli):
    code, out, _ = run_cli("check", "-q", "--spec-format", "gr1c", "-",
                           input="SYS: y;\nSYSGOAL: []<>y;\n")
    assert (code, out) == (0, "realizable\n")
    err = input_error(run_cli, "check", "--spec-format", "slugsin", "-",
                      input="[INPUT]\na\n[SYS_TRANS]\n& a\n")
    assert_error_at(err, "<stdin>", 4, 4, "premature end of line")
