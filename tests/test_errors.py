"""Every input error of DESIGN section 6: file:line:column, the text, exit 2, no traceback.

Each test writes a spec to ``tmp_path``, runs ``gr1split check`` on it through
the CLI and checks the exit status, the place (line and column, 1-based) and
the message. Formula errors are checked in both formats.
"""

from __future__ import annotations

import pytest

# Lines 1-6; a section written after it starts on line 7, its first item on line 8.
DECLARATIONS = """\
env_vars:
  x: bool
  n: "0..13"
sys_vars:
  y: bool
  m: "0..13"
"""
# Column of the first character of the formula in '  - "..."'.
FORMULA_COLUMN = 6


def write(tmp_path, name: str, content: str | bytes):
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


def input_error(run_cli, *args: str, input: str | None = None) -> str:
    """Run the CLI, assert an input error (exit 2, nothing on stdout), return stderr."""
    code, out, err = run_cli(*args, input=input)
    assert code == 2, (code, out, err)
    assert out == ""
    assert "Traceback" not in err
    return err


def assert_error_at(err: str, source, line: int, column: int, *fragments: str) -> None:
    """The first line of stderr names source:line:column and holds every fragment."""
    first = err.splitlines()[0]
    assert first.startswith(f"{source}:{line}:{column}: error: "), err
    for fragment in fragments:
        assert fragment in first, (fragment, err)


def yaml_formula(tmp_path, section: str, formula: str):
    return write(tmp_path, "spec.yaml", f'{DECLARATIONS}{section}:\n  - "{formula}"\n')


# ---- formulas (YAML) ---------------------------------------------------------------

SYNTAX = [
    # formula, offset of the error in the formula, fragments of the message
    ("x y", 2, ["expected an operator or the end of the formula", "'y'"]),
    ("x & & y", 4, ["expected a formula, found '&'"]),
    ("x && || y", 5, ["expected a formula, found '||'"]),
    ("(x & y", 6, ["unbalanced '(' at column 6", "found the end of the formula"]),
    ("((x) | y", 8, ["unbalanced '(' at column 6"]),
    ("x & y)", 5, ["unbalanced ')'"]),
    ("x &", 3, ["ends after '&'", "right operand"]),
    ("x ->", 4, ["ends after '->'"]),
    ("!", 1, ["ends after '!'"]),
    ("", 0, ["empty formula"]),
    ("   ", 0, ["empty formula"]),
    ("()", 1, ["empty parentheses"]),
    ("x $ y", 2, ["unexpected character '$'"]),
    ("n = 1x", 4, ["may not start with a digit", "'1x'"]),
    ("y''", 2, ["primed only once"]),
    ("(x)' & y", 3, ["only a variable can be primed"]),
    ("' x", 0, ["a prime must follow a variable name"]),
]


@pytest.mark.parametrize(("formula", "offset", "fragments"), SYNTAX, ids=[s[0] for s in SYNTAX])
def test_formula_syntax(run_cli, tmp_path, formula, offset, fragments):
    path = yaml_formula(tmp_path, "sys_safety", formula)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, FORMULA_COLUMN + offset, *fragments)
    assert err.splitlines()[1:] == ([f"    {formula}"] if formula.strip() else [])


TEMPORAL = [
    ("[] x", 0, "'[]'"),
    ("<> x", 0, "'<>'"),
    ("[]<> y", 0, "'[]'"),
    ("x & <>y", 4, "'<>'"),
    ("G x", 0, "'G'"),
    ("F(y)", 0, "'F'"),
    ("next !y", 0, "'next'"),
    ("x U y", 2, "'U'"),
]


@pytest.mark.parametrize(("formula", "offset", "operator"), TEMPORAL, ids=[t[0] for t in TEMPORAL])
def test_temporal_operator(run_cli, tmp_path, formula, offset, operator):
    path = yaml_formula(tmp_path, "sys_prog", formula)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, FORMULA_COLUMN + offset, f"temporal operator {operator}",
                    "not allowed inside a formula")


def test_angle_brackets_as_not_equal(run_cli, tmp_path):
    path = yaml_formula(tmp_path, "sys_safety", "n <> m")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, FORMULA_COLUMN + 2, "for 'not equal' write '!='")


SEMANTIC = [
    # section, formula, offset, fragments
    ("sys_safety", "z", 0, ["unknown name 'z'"]),
    ("sys_safety", "x & y & zz'", 8, ["unknown name 'zz'"]),
    ("sys_safety", "true", 0, ["unknown name 'true'", "did you mean TRUE?"]),
    ("sys_safety", "x = 1", 0, ["'=' compares integers", "this side is a condition", "'<->'"]),
    ("sys_safety", "n < y", 4, ["'<' compares integers"]),
    ("sys_safety", "n", 0, ["integer term, not a condition"]),
    ("sys_safety", "y & m' + 1", 4, ["'&' needs conditions on both sides", "integer term"]),
    ("sys_safety", "!n", 1, ["'!' needs a condition"]),
    ("sys_safety", "x + 1 = n", 0, ["'+' needs integer terms", "found a condition"]),
    ("sys_safety", "n = m - y'", 8, ["'-' needs integer terms"]),
    ("sys_safety", "-x", 1, ["unary '-' needs an integer term"]),
    ("env_init", "x'", 0, ["env_init may not prime variables", "an environment variable"]),
    ("sys_init", "x & y'", 4, ["sys_init may not prime variables", "a system variable"]),
    ("env_safety", "x' -> y'", 6, ["env_safety may not prime system variables",
                                    "\"y'\" is a system variable"]),
    ("env_init", "x & n = m", 8, ["env_init may not read system variables",
                                  "'m' is a system variable"]),
]


@pytest.mark.parametrize(("section", "formula", "offset", "fragments"), SEMANTIC,
                         ids=[f"{s[0]}:{s[1]}" for s in SEMANTIC])
def test_formula_meaning(run_cli, tmp_path, section, formula, offset, fragments):
    path = yaml_formula(tmp_path, section, formula)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, FORMULA_COLUMN + offset, *fragments)
    assert err.splitlines()[1].strip() == formula


def test_section_as_a_single_formula(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_init: x & zz\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 7, 15, "unknown name 'zz'")


def test_formula_folded_over_lines(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_safety:\n  - x &\n    zz\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 9, 5, "unknown name 'zz'")


def test_formula_in_a_block_scalar(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_safety:\n  - |\n    x &\n      (y |\n"
                 "      zz)\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 11, 7, "unknown name 'zz'")


def test_multiline_formula_is_shown_whole(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_safety:\n  - |\n    x &\n    zz\n")
    err = input_error(run_cli, "check", str(path))
    assert err.splitlines()[1:] == ["    x &", "    zz"]


def test_formula_in_single_quotes_with_primes(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_safety:\n  - 'y'' <-> zz'\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 14, "unknown name 'zz'")


def test_formula_with_escapes_in_double_quotes(run_cli, tmp_path):
    # Two escaped backslashes before the error: the column is that of the source.
    path = write(tmp_path, "spec.yaml", DECLARATIONS + 'sys_safety:\n  - "x /\\\\ y \\\\/ zz"\n')
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 18, "unknown name 'zz'")


def test_backslash_escape_trap(run_cli, tmp_path):
    # In double quotes YAML reads '\ ' as a space: '/\ ' becomes '/ '.
    path = write(tmp_path, "spec.yaml", DECLARATIONS + 'sys_safety:\n  - "x /\\ y"\n')
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 8, "unexpected character '/'", "backslash starts an escape",
                    "single quotes")


# ---- declarations (YAML) -----------------------------------------------------------


def test_duplicate_within_env(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "env_vars:\n  x: bool\n  x: \"0..3\"\nsys_vars: {}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 3, 3, "'x' appears twice in env_vars", "first at")
    assert f"{path}:2:3" in err


def test_duplicate_across_env_and_sys(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_prog: []\n").read_text()
    path = write(tmp_path, "spec.yaml", path.replace("  m: \"0..13\"", "  n: bool"))
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 6, 3, "variable 'n' is declared twice",
                    f"first as an environment variable at {path}:3:3")


@pytest.mark.parametrize("domain", ['"5..2"', "[5, 2]"])
def test_empty_range(run_cli, tmp_path, domain):
    path = write(tmp_path, "spec.yaml", f"env_vars:\n  x: bool\nsys_vars:\n  m: {domain}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 4, 3, "empty range 5..2 for 'm'")
    assert err.splitlines()[1].strip() == f"m: {domain}"


@pytest.mark.parametrize("domain", ["int", '"0...3"', "[0]", "[0, 1.5]", "5", "", "{a: 1}"])
def test_bad_domain(run_cli, tmp_path, domain):
    path = write(tmp_path, "spec.yaml", f"env_vars:\n  x: bool\nsys_vars:\n  m: {domain}\n")
    err = input_error(run_cli, "check", str(path))
    column = 6 if domain else 5  # an empty value is placed right after the colon
    assert_error_at(err, path, 4, column, "the domain of 'm' must be bool")


@pytest.mark.parametrize("name", ["1x", '"x y"', "x'", "TRUE", "'a-b'"])
def test_bad_variable_name(run_cli, tmp_path, name):
    path = write(tmp_path, "spec.yaml", f"env_vars:\n  x: bool\nsys_vars:\n  {name}: bool\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 4, 3)
    assert "not a variable name" in err or "is a constant" in err


def test_unknown_key(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_safty: []\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 7, 1, "unknown key 'sys_safty'", "did you mean 'sys_safety'?")


@pytest.mark.parametrize("missing", ["env_vars", "sys_vars"])
def test_missing_vars(run_cli, tmp_path, missing):
    other = "sys_vars" if missing == "env_vars" else "env_vars"
    path = write(tmp_path, "spec.yaml", f"{other}:\n  x: bool\nsys_prog: [x]\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 1, f"missing key '{missing}'")


def test_vars_must_be_a_mapping(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "env_vars: [x, y]\nsys_vars: {}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 11, "env_vars must be a mapping")


def test_spec_must_be_a_mapping(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "- env_vars\n- sys_vars\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 1, "the spec must be a mapping")


def test_key_twice(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_prog: [y]\nsys_prog: [x]\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 1, "'sys_prog' appears twice in the spec")


# ---- YAML itself ------------------------------------------------------------------


def test_yaml_syntax_error(run_cli, tmp_path):
    text = 'env_vars:\n  x: bool\nsys_vars: {y: bool\nsys_prog: ["y"]\n'
    path = write(tmp_path, "spec.yaml", text)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 4, 9, "YAML syntax: expected ',' or '}'",
                    "while parsing a flow mapping at line 3, column 11")


def test_yaml_two_documents(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "env_vars: {}\nsys_vars: {}\n---\nsys_prog: []\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 3, 1, "expected a single document in the stream but found another")


@pytest.mark.parametrize(("text", "line", "column", "indicator"), [
    ("env_vars: &v\n  x: bool\nsys_vars:\n  y: bool\n", 1, 11, "'&' as an anchor"),
    ('env_vars: {x: bool}\nsys_vars: {y: bool}\nsys_safety: !!seq\n  - "y"\n', 3, 13,
     "'!' as a tag"),
], ids=["anchor on a mapping", "tag on a list"])
def test_yaml_anchor_or_tag_on_a_section(run_cli, tmp_path, text, line, column, indicator):
    path = write(tmp_path, "spec.yaml", text)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, line, column, f"YAML reads the leading {indicator}",
                    "a spec uses no YAML tags, anchors or aliases: remove it")


def test_a_key_that_is_no_name(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "env_vars:\n  [x, z]: bool\nsys_vars:\n  y: bool\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 2, 3, "a key of env_vars must be a plain name")


def test_yaml_bad_indentation(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "env_vars:\n  x: bool\n   z: bool\nsys_vars: {}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 3, 5, "YAML syntax: ")


TRAPS = [
    # item as written, column of the trap, what YAML read, the advice
    ("!x & y", "'!' as a tag", '"!x & y"'),
    ("!x", "'!' as a tag", '"!x"'),
    ("! x", "'!' as a tag", '"! x"'),
    ("!(x | y) -> y'", "'!' as a tag", "\"!(x | y) -> y'\""),
    ("*x", "'*' as an alias", '"*x"'),
    ("*x | y", "'*' as an alias", '"*x | y"'),
    ("&x y", "'&' as an anchor", '"&x y"'),
    ("[]<> y", "'[]' as an empty list", '"[]<> y"'),
    ("@x", "'@' as a reserved character", '"@x"'),
    ("!x /\\ y", "'!' as a tag", "'!x /\\ y'"),
]


@pytest.mark.parametrize(("item", "what", "quoted"), TRAPS, ids=[t[0] for t in TRAPS])
def test_yaml_swallows_a_formula(run_cli, tmp_path, item, what, quoted):
    path = write(tmp_path, "spec.yaml", f"{DECLARATIONS}sys_prog:\n  - y\n  - {item}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 9, 5, f"YAML reads the leading {what}", f"quote it: {quoted}")
    assert err.splitlines()[1].strip() == f"- {item}"


def test_yaml_swallows_a_formula_after_a_key(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "env_init: !x\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 7, 11, "'!' as a tag", 'quote it: "!x"')


def test_anchor_and_alias_pair(run_cli, tmp_path):
    # A defined alias would silently repeat a formula: a spec uses none.
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_prog:\n  - &g y\n  - *g\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 5, "'&' as an anchor")


@pytest.mark.parametrize(("item", "kind"), [("[x, y]", "a list"), ("x: y", "a mapping"),
                                            ("{x}", "a mapping"), ("[]", "a list")])
def test_collection_where_a_formula_belongs(run_cli, tmp_path, item, kind):
    path = write(tmp_path, "spec.yaml", f"{DECLARATIONS}sys_safety:\n  - {item}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 5, f"sys_safety: expected a formula, but YAML read {kind}",
                    "quoted string")


def test_mapping_as_a_section(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_prog: {}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 7, 11, "sys_prog: expected a formula, but YAML read a mapping")


def test_empty_list_item(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_prog:\n  - y\n  -\n")
    err = input_error(run_cli, "check", str(path))
    assert "empty formula" in err.splitlines()[0]
    assert err.startswith(f"{path}:9:")


# ---- files --------------------------------------------------------------------------


@pytest.mark.parametrize("content", ["", "\n\n", "# only a comment\n"])
def test_empty_yaml_file(run_cli, tmp_path, content):
    path = write(tmp_path, "spec.yaml", content)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 1, "empty spec", "'env_vars'")


@pytest.mark.parametrize("content", ["", "# nothing\n\n"])
def test_empty_slugs_file(run_cli, tmp_path, content):
    path = write(tmp_path, "spec.structuredslugs", content)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 1, "empty spec", "[INPUT]")


def test_not_utf8(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", b"env_vars:\n  x: b\xffol\nsys_vars: {}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 2, 7, "not UTF-8", "0xff")


def test_nul_byte(run_cli, tmp_path):
    path = write(tmp_path, "spec.structuredslugs", b"[INPUT]\nx\n[OUTPUT]\ny\x00\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 4, 2, "NUL byte")


def test_control_character(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", "env_vars:\n  x: bool\x07\nsys_vars: {}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 2, 10, "'\\x07' is not allowed")


def test_unknown_extension(run_cli, tmp_path):
    path = write(tmp_path, "spec.txt", DECLARATIONS)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 1, "cannot tell the spec format", "--spec-format")


def test_unknown_extension_with_format(run_cli, tmp_path):
    path = write(tmp_path, "spec.txt", DECLARATIONS + "sys_prog: [zz]\n")
    err = input_error(run_cli, "check", "--spec-format", "yaml", str(path))
    assert_error_at(err, path, 7, 12, "unknown name 'zz'")


def test_missing_file(run_cli, tmp_path):
    path = tmp_path / "nothing.yaml"
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 1, 1, "cannot read the spec", "No such file")


def test_stdin_needs_a_format(run_cli):
    err = input_error(run_cli, "check", "-", input=DECLARATIONS)
    assert_error_at(err, "<stdin>", 1, 1, "--spec-format yaml|slugs")


def test_stdin_error_is_placed(run_cli):
    err = input_error(run_cli, "check", "--spec-format", "yaml", "-",
                      input=DECLARATIONS + "sys_prog: [zz]\n")
    assert_error_at(err, "<stdin>", 7, 12, "unknown name 'zz'")


# ---- structured slugs ---------------------------------------------------------------

SLUGS = """\
[INPUT]
x
n:0...13

[OUTPUT]
y
m:0...13
"""  # lines 1-7; a section written after it starts on line 8


def slugs(tmp_path, text: str):
    return write(tmp_path, "spec.structuredslugs", text)


def test_slugs_unknown_section(run_cli, tmp_path):
    path = slugs(tmp_path, SLUGS + "  [SYS_TRANSITIONS]\ny'\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 3, "unknown section [SYS_TRANSITIONS]", "[SYS_TRANS]")


def test_slugs_misspelled_section(run_cli, tmp_path):
    path = slugs(tmp_path, SLUGS + "[SYS TRANS]\ny'\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, 1, "unknown section [SYS TRANS]")


def test_slugs_text_before_first_section(run_cli, tmp_path):
    path = slugs(tmp_path, "# a comment\n  x\n" + SLUGS)
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 2, 3, "text before the first section header")


@pytest.mark.parametrize(("line", "column", "fragment"), [
    ("z:0..3", 3, "lo...hi with three dots"),
    ("z:a...b", 3, "lo...hi with three dots"),
    ("z: 1 ... ", 4, "lo...hi with three dots"),
    ("z:", 3, "lo...hi with three dots"),
    ("z w", 1, "one variable a line"),
    ("1z", 1, "not a variable name"),
    ("z:5...2", 1, "empty range 5..2"),
    ("x", 1, "variable 'x' is declared twice"),
])
def test_slugs_bad_variable_line(run_cli, tmp_path, line, column, fragment):
    path = slugs(tmp_path, SLUGS + line + "\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 8, column, fragment)
    assert err.splitlines()[1].strip() == line.strip()


@pytest.mark.parametrize(("section", "line", "column", "fragment"), [
    ("SYS_TRANS", "x & & y", 5, "expected a formula, found '&'"),
    ("SYS_TRANS", "  (x | y", 9, "unbalanced '('"),
    ("SYS_TRANS", "x |", 4, "ends after '|'"),
    ("SYS_TRANS", "x ? y", 3, "unexpected character '?'"),
    ("SYS_TRANS", "x & zz  # comment", 5, "unknown name 'zz'"),
    ("SYS_TRANS", "n = y", 5, "'=' compares integers"),
    ("SYS_TRANS", "n & y", 1, "'&' needs conditions"),
    ("SYS_TRANS", "x + 1 = n", 1, "'+' needs integer terms"),
    ("ENV_INIT", "x'", 1, "env_init may not prime variables"),
    ("ENV_INIT", "!y", 2, "env_init may not read system variables"),
    ("SYS_INIT", "y' = x", 1, "sys_init may not prime variables"),
    ("ENV_TRANS", "x' <-> y'", 8, "env_safety may not prime system variables"),
    ("SYS_LIVENESS", "[]<> y", 1, "temporal operator '[]'"),
    ("SYS_LIVENESS", "G y", 1, "temporal operator 'G'"),
])
def test_slugs_formula_errors(run_cli, tmp_path, section, line, column, fragment):
    path = slugs(tmp_path, SLUGS + f"[{section}]\n\n{line}\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 10, column, fragment)


def test_slugs_error_in_a_repeated_section(run_cli, tmp_path):
    path = slugs(tmp_path, SLUGS + "[SYS_TRANS]\ny'\n[ENV_TRANS]\nx'\n[SYS_TRANS]\ny' & zz\n")
    err = input_error(run_cli, "check", str(path))
    assert_error_at(err, path, 13, 6, "unknown name 'zz'")


# ---- the solver refuses, the input is to blame ------------------------------------------


def test_decompose_needs_singletons(run_cli, tmp_path):
    path = write(tmp_path, "spec.yaml", DECLARATIONS + "sys_prog:\n  - y & m = 1 & x & n = 2\n"
                 "  - m = 3\n")
    err = input_error(run_cli, "check", "--method", "decompose", str(path))
    assert_error_at(err, path, 9, 5, "--method decompose needs singleton guarantees",
                    "guarantee 2", "not a singleton")


# ---- warnings: legal input, the verdict is still given ------------------------------------


@pytest.fixture
def wide(monkeypatch):
    """A wide console, so that these tests see what is said however it is wrapped."""
    monkeypatch.setenv("COLUMNS", "1000")


def warned(run_cli, path) -> tuple[str, str]:
    """Run check on a spec that warns: the verdict comes anyway. Returns (stdout, stderr)."""
    code, out, err = run_cli("check", str(path))
    assert code in (0, 1), err
    assert out in ("realizable\n", "unrealizable\n")
    assert "error" not in err and "Traceback" not in err
    return out, err


def test_warning_stays_on_one_line(run_cli, tmp_path, monkeypatch):
    # Editors and scripts read "file:line:column: warning: ..." a line at a time.
    monkeypatch.setenv("COLUMNS", "80")
    deep = tmp_path / ("d" * 60)
    deep.mkdir()
    path = yaml_formula(deep, "sys_safety", "x -> y -> y'")
    _, err = warned(run_cli, path)
    assert any(line.startswith(f"{path}:8:13: warning: chained '->' without parentheses")
               and line.endswith("add parentheses to say which you mean")
               for line in err.splitlines()), err


def test_warning_chained_implication(run_cli, tmp_path, wide):
    path = yaml_formula(tmp_path, "sys_safety", "x -> y -> y'")
    out, err = warned(run_cli, path)
    assert f"{path}:8:{FORMULA_COLUMN + 7}: warning: chained '->' without parentheses" in err
    assert "(a -> b) -> c" in err


@pytest.mark.parametrize("formula", ["x -> (y -> y')", "(x -> y) -> y'", "x -> y"])
def test_no_warning_for_one_implication(run_cli, tmp_path, formula, wide):
    path = yaml_formula(tmp_path, "sys_safety", formula)
    _, err = warned(run_cli, path)
    assert "warning" not in err


def test_warning_chained_implication_slugs(run_cli, tmp_path, wide):
    path = slugs(tmp_path, SLUGS + "[SYS_TRANS]\nx --> y --> y'\n")
    _, err = warned(run_cli, path)
    assert f"{path}:9:9: warning: chained '->'" in err


@pytest.mark.parametrize(("formula", "offset"), [("n = 20", 2), ("m' + 1 < 0", 7),
                                                 ("y | n - m > 13", 10), ("n >= -1 & 14 <= m", 13)])
def test_warning_comparison_never_holds(run_cli, tmp_path, formula, offset, wide):
    path = yaml_formula(tmp_path, "sys_safety", formula)
    out, err = warned(run_cli, path)
    assert f"{path}:8:{FORMULA_COLUMN + offset}: warning: comparison" in err
    assert "can never hold" in err


def test_never_holding_comparison_is_false(run_cli, tmp_path, wide):
    # sys_safety "n = 20" with n in 0..13 is FALSE: the system has no move.
    path = yaml_formula(tmp_path, "sys_safety", "n = 20")
    out, _ = warned(run_cli, path)
    assert out == "unrealizable\n"
    path = yaml_formula(tmp_path, "sys_safety", "!(n = 20)")
    out, _ = warned(run_cli, path)
    assert out == "realizable\n"
