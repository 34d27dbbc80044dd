"""Reading a strategy file (JSON, schema ``gr1split-strategy`` version 1).

:func:`read_strategy` reads and schema-checks a file; :class:`StrategyFile`
holds its checked contents with every state as a tuple of values (env
variables, then sys variables, in the spec's declaration order), ready for the
explicit checks of :mod:`gr1split.output.verify`. :func:`load_strategy` is
the same check, returning the JSON data instead.
"""

from __future__ import annotations

import json
import re
import sys
from operator import itemgetter

from gr1split.errors import Location, SpecError, place
from gr1split.lang.spec import Spec

FORMAT = "gr1split-strategy"
VERSION = 1
_NODE_KEYS = ("id", "state", "memory", "next")
_TOP_KEYS = ("format", "version", "env_vars", "sys_vars", "initial", "nodes")


def read_strategy(path: str, spec: Spec | None = None, kind: type | None = None):
    """Read a strategy file (``-`` is standard input) and check its schema.

    Returns the checked contents, a ``kind`` (default :class:`StrategyFile`),
    which the verifiers take as they are, without checking them again. A
    problem with the file is a :class:`SpecError` naming the file: JSON
    syntax (at its line and column), a wrong format or version, a missing
    key, an id out of order, a value outside its declared domain, a
    successor id out of range. With ``spec``, the declared variables and
    domains must also be the spec's.
    """
    source, text, data = _read_json(path)
    return (kind or StrategyFile)(data, source, spec, text)


def load_strategy(path: str, spec: Spec | None = None, kind: type | None = None) -> dict:
    """The JSON data of a strategy file, its schema checked as by :func:`read_strategy`."""
    source, text, data = _read_json(path)
    (kind or StrategyFile)(data, source, spec, text)
    return data


def _read_json(path: str) -> tuple[str, str, object]:
    """(the name to report, the text, the parsed JSON) of a file or ``-``."""
    source = "<stdin>" if path == "-" else path
    start = Location(source, 1, 1)
    try:
        if path == "-":
            raw = sys.stdin.buffer.read()
        else:
            with open(path, "rb") as stream:
                raw = stream.read()
    except OSError as exc:
        raise SpecError(f"cannot read the strategy: {exc.strerror}", start) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError("the strategy file is not UTF-8 text", start) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        where = Location(source, exc.lineno, exc.colno)
        raise SpecError(f"JSON syntax: {exc.msg}", where) from None
    return source, text, data


def spec_domain(variable) -> tuple[int, int] | None:
    return None if variable.is_bool else (variable.lo, variable.hi)


def show_domain(domain: tuple[int, int] | None) -> str:
    return "bool" if domain is None else f"{domain[0]}..{domain[1]}"


def show_value(value) -> str:
    if value is True:
        return "true"
    if value is False:
        return "false"
    return str(value)


def show_state(names: list[str], values, prime: str = "") -> str:
    return ", ".join(f"{n}{prime}={show_value(v)}" for n, v in zip(names, values))


class StrategyFile:
    """The checked contents of a strategy file, states as tuples.

    A state tuple lists the values of the env variables, then the sys
    variables, in the spec's declaration order (the file's, without a spec).
    Every schema problem is a :class:`SpecError` at line 1, column 1 of the
    file (the JSON parser keeps no places), but a node's: given the file's
    ``text``, that is at the node's line when the node starts a line of its
    own, as gr1split's writer lays nodes out (``{"id": k, ...``), and the
    line is shown. A schema with more keys subclasses it
    (:mod:`gr1split.output.verify_counter`).
    """

    FORMAT = FORMAT
    VERSION = VERSION
    NODE_KEYS = _NODE_KEYS
    TOP_KEYS = _TOP_KEYS

    def __init__(self, data, source: str, spec: Spec | None, text: str | None = None):
        self.source = source
        self.text = text  # for the places of errors, while checking
        self.spec = spec  # what the declarations were checked against (None: nothing)
        if not isinstance(data, dict):
            raise self.error("the top level must be a JSON object")
        for key in self.TOP_KEYS:
            if key not in data:
                raise self.error(f"missing key {key!r}")
        if data["format"] != self.FORMAT:
            found = json.dumps(data["format"])
            raise self.error(f"\"format\" is {found}, expected \"{self.FORMAT}\"")
        if type(data["version"]) is not int or data["version"] != self.VERSION:
            raise self.error(
                f"\"version\" is {json.dumps(data['version'])}; "
                f"this gr1split reads version {self.VERSION}"
            )
        declared = {}
        for owner in ("env_vars", "sys_vars"):
            table = data[owner]
            if not isinstance(table, dict):
                raise self.error(f"{owner!r} must be an object: name -> domain")
            for name, domain in table.items():
                if name in declared:
                    raise self.error(f"variable {name!r} is in both env_vars and sys_vars")
                declared[name] = self.domain(domain, f"{owner}.{name}")
        if spec is None:
            self.env_names = list(data["env_vars"])
            self.sys_names = list(data["sys_vars"])
        else:
            self.compare(data, declared, spec)
            self.env_names = list(spec.env_vars)
            self.sys_names = list(spec.sys_vars)
        self.names = self.env_names + self.sys_names
        self.position = {name: k for k, name in enumerate(self.names)}
        self.domains = [declared[name] for name in self.names]
        self.read_nodes(data["nodes"])
        self.read_initial(data["initial"])
        self._ids: dict[tuple[int, ...], tuple[list[int], list]] = {}
        self.text = None  # checked: the text is not needed any more

    def error(self, message: str) -> SpecError:
        return SpecError(f"not a {self.FORMAT} file: {message}", Location(self.source, 1, 1))

    def at_node(self, error: SpecError, k: int) -> SpecError:
        """``error``, about node ``k``, moved to the node's line when one starts with it."""
        found = None if self.text is None else re.search(
            rf'^[ \t]*(\{{)"id": {k}[,}}]', self.text, re.M)
        if found is None:
            return error
        at, line = place(self.source, self.text, found.start(1))
        return SpecError(error.message, at, line)

    def domain(self, value, where: str) -> tuple[int, int] | None:
        """A declared domain: None for "bool", (lo, hi) for [lo, hi]."""
        if value == "bool":
            return None
        if (
            isinstance(value, list)
            and len(value) == 2
            and all(type(v) is int for v in value)
            and value[0] <= value[1]
        ):
            return (value[0], value[1])
        raise self.error(
            f"{where}: a domain is \"bool\" or [lo, hi] with integers lo <= hi, "
            f"not {json.dumps(value)}"
        )

    def compare(self, data: dict, declared: dict, spec: Spec) -> None:
        """The file's declarations must be the spec's, owner and domain."""

        def differ(message: str) -> SpecError:
            where = Location(self.source, 1, 1)
            return SpecError(f"the strategy does not fit the spec: {message}", where)

        sides = (("env_vars", spec.env_vars, "input"), ("sys_vars", spec.sys_vars, "output"))
        for owner, mine, word in sides:
            for name in data[owner]:
                if name not in spec.env_vars and name not in spec.sys_vars:
                    raise differ(f"{owner} declares {name!r}, which the spec does not declare")
                if name not in mine:
                    raise differ(f"{owner} declares {name!r}, which is not a spec {word}")
            for name, variable in mine.items():
                if name not in data[owner]:
                    raise differ(f"{owner} lacks the spec's {word} {name!r}")
                if declared[name] != spec_domain(variable):
                    raise differ(
                        f"{owner}.{name} has domain {show_domain(declared[name])}, "
                        f"but the spec says {show_domain(spec_domain(variable))}"
                    )

    def read_nodes(self, nodes) -> None:
        if not isinstance(nodes, list):
            raise self.error("\"nodes\" must be a list")
        count = len(nodes)
        self.checks = {}
        for name, domain in zip(self.names, self.domains):
            if domain is None:
                self.checks[name] = (lambda v: type(v) is bool, "true or false")
            else:
                lo, hi = domain
                self.checks[name] = (
                    lambda v, lo=lo, hi=hi: type(v) is int and lo <= v <= hi,
                    f"an integer in {lo}..{hi}",
                )
        self.states: list[tuple] = []
        self.succ: list[list[int]] = []
        for k, node in enumerate(nodes):
            try:
                self.read_one_node(k, node, count)
            except SpecError as exc:
                raise self.at_node(exc, k) from None

    def read_one_node(self, k: int, node, count: int) -> None:
        if not isinstance(node, dict):
            raise self.error(f"nodes[{k}] must be an object")
        for key in self.NODE_KEYS:
            if key not in node:
                raise self.error(f"nodes[{k}] lacks the key {key!r}")
        if type(node["id"]) is not int or node["id"] != k:
            raise self.error(
                f"nodes[{k}] has id {json.dumps(node['id'])}; "
                "ids must be 0..N-1 in list order"
            )
        self.read_memory(k, node["memory"])
        self.states.append(self.read_values(f"node {k}: state", node["state"], self.names))
        self.read_node(k, node)
        nxt = node["next"]
        if not isinstance(nxt, list):
            raise self.error(f"node {k}: \"next\" must be a list of node ids")
        for v in nxt:
            if type(v) is not int or not 0 <= v < count:
                raise self.error(
                    f"node {k}: successor {json.dumps(v)} is not a node id "
                    f"(there are {count} nodes)"
                )
        self.succ.append(list(nxt))

    def read_memory(self, k: int, memory) -> None:
        if type(memory) is not int:
            raise self.error(f"node {k}: \"memory\" must be an integer")

    def read_node(self, k: int, node: dict) -> None:
        """A subclass's hook for the keys of its schema (none here)."""

    def read_values(self, what: str, values, names: list[str]) -> tuple:
        """The values of ``names`` in the object ``values`` (exactly those keys, in domain)."""
        if not isinstance(values, dict):
            raise self.error(f"{what} must be an object")
        wanted = set(names)
        if len(values) != len(wanted) or not wanted.issuperset(values):
            unknown = sorted(set(values) - wanted)
            if unknown:
                raise self.error(f"{what} assigns {unknown[0]!r}, undeclared")
            missing = [name for name in names if name not in values]
            raise self.error(f"{what} lacks a value for {missing[0]!r}")
        out = []
        for name in names:
            value = values[name]
            ok, expected = self.checks[name]
            if not ok(value):
                raise self.error(f"{what}: {name} = {json.dumps(value)} is not {expected}")
            out.append(value)
        return tuple(out)

    def read_initial(self, initial) -> None:
        if not isinstance(initial, list):
            raise self.error("\"initial\" must be a list of node ids")
        for v in initial:
            if type(v) is not int or not 0 <= v < len(self.states):
                raise self.error(
                    f"initial node {json.dumps(v)} is not a node id "
                    f"(there are {len(self.states)} nodes)"
                )
        self.initial = list(initial)

    def ids(self, indices: tuple[int, ...]) -> tuple[list[int], list]:
        """Intern every node's projection on ``indices``: (id per node, key per id)."""
        if indices not in self._ids:
            self._ids[indices] = intern(self.states, indices)
        return self._ids[indices]

    def show(self, node: int) -> str:
        """``node 3 (x=true, n=2, y=false)``."""
        return f"node {node} ({show_state(self.names, self.states[node])})"


def intern(rows: list[tuple], indices: tuple[int, ...]) -> tuple[list[int], list]:
    """Number the distinct projections of ``rows`` on ``indices``."""
    if not indices:
        return [0] * len(rows), [()]
    get = itemgetter(*indices)
    table: dict = {}
    ids = [table.setdefault(get(row), len(table)) for row in rows]
    keys = list(table)
    if len(indices) == 1:
        keys = [(key,) for key in keys]
    return ids, keys
