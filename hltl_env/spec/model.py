"""The hierarchical spec: a tree of co-safe LTLf nodes, loaded from YAML and validated.

A spec file (one task per file, see ``specs/``)::

    name: opp_task2
    instruction: "Robot_1 is tasked with ..."      # the human text, when there is one
    map: supermarket                               # omit for specs with only declared propositions
    agents: {r1: {start: dock, type: picker}}
    roles: {a: {type: picker}}                     # optional: robots chosen by the planner
    propositions: {packing: {region: packing}}     # optional: more propositions (see Proposition)
    root: t1
    nodes:
      t1: "F(t1_1 & F t1_2)"
      t1_1: "F furniture_r1"
      t1_2: "F dock_r1"                            # starts once t1_1 is done

A node's children are the node ids its formula mentions (composite propositions). Validation
(``validate``) checks every rule of docs/semantics.md and raises ``SpecError`` naming the file,
the line, the node and the column.
"""

from __future__ import annotations

import os
import re
import tempfile
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TypeAlias

import yaml

from hltl_env import budget, data
from hltl_env.errors import HLTLError, ParseError, SpecError, SpecWarning, did_you_mean
from hltl_env.logic import Formula, atom_positions, parse
from hltl_env.logic.dfa import MAX_TABLE_APS
from hltl_env.world import MapLike, WorldMap, load_map, yamlsafe

ID = re.compile(r"[a-z][a-z0-9_]*\Z")
#: Most nodes a spec may have, and most agents + roles (clear errors above; see README).
MAX_SPEC_NODES = 10_000
MAX_SPEC_AGENTS = 1_000
MAX_SPEC_PROPOSITIONS = 10_000
MAX_ERRORS = 20  # a spec's errors reported by one load (the count says how many more)
TOP_KEYS = ("name", "instruction", "description", "map", "agents", "roles", "propositions",
            "root", "nodes")


@dataclass(frozen=True)
class Agent:
    """A robot: the region it starts in and, for task allocation, its type."""

    start: str | None = None
    type: str | None = None

    def __post_init__(self) -> None:
        _optional_str(self.start, "Agent start")
        _optional_str(self.type, "Agent type")


@dataclass(frozen=True)
class Role:
    """A robot slot the planner fills with an agent of ``type`` (one role is one robot)."""

    type: str | None = None

    def __post_init__(self) -> None:
        _optional_str(self.type, "Role type")


@dataclass(frozen=True)
class Proposition:
    """A declared proposition: true when one of ``agents`` (None: any agent) is in ``region``.

    Without a region the proposition is *free*: only a label-driven monitor can evaluate it
    (the dishwasher example has no map).
    """

    region: str | None = None
    agents: tuple[str, ...] | None = None
    description: str = ""

    def __post_init__(self) -> None:
        _optional_str(self.region, "Proposition region")
        if self.agents is not None and not (
                isinstance(self.agents, tuple) and all(isinstance(a, str) for a in self.agents)):
            raise SpecError(f"Proposition agents must be a tuple of agent ids, got "
                            f"{_short(self.agents)}")
        if not isinstance(self.description, str):
            raise SpecError(f"Proposition description must be a string, got "
                            f"{_short(self.description)}")


def _short(x: Any, limit: int = 60) -> str:
    r = repr(x)
    return r if len(r) <= limit else r[:limit - 3] + "..."


def _optional_str(value: Any, what: str) -> None:
    if value is not None and not isinstance(value, str):
        raise SpecError(f"{what} must be a string, got {type(value).__name__} {_short(value)}")


@dataclass(frozen=True, eq=False)
class Spec:
    """A validated hierarchical LTL spec. Build it with ``load_spec``; treat it as immutable."""

    name: str
    root: str
    nodes: Mapping[str, str]
    instruction: str = ""
    map: str | None = None
    agents: Mapping[str, Agent] = field(default_factory=dict)
    roles: Mapping[str, Role] = field(default_factory=dict)
    propositions: Mapping[str, Proposition] = field(default_factory=dict)
    source: str | None = None
    lines: Mapping[str, int] = field(default_factory=dict, repr=False)
    # derived by validate()
    formulas: Mapping[str, Formula] = field(default_factory=dict, repr=False)
    children: Mapping[str, tuple[str, ...]] = field(default_factory=dict, repr=False)
    parent: Mapping[str, str | None] = field(default_factory=dict, repr=False)
    level: Mapping[str, int] = field(default_factory=dict, repr=False)
    node_ids: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for what, value in (("name", self.name), ("root", self.root),
                            ("instruction", self.instruction)):
            if not isinstance(value, str):
                raise SpecError(f"Spec {what} must be a string, got {type(value).__name__} "
                                f"{_short(value)}", file=_file_of(self.source))
        _optional_str(self.map, "Spec map")
        if self.source is not None and not isinstance(self.source, str):
            raise SpecError(f"Spec source must be a path string, got {_short(self.source)}")
        tables: tuple[tuple[str, Any, type], ...] = (
            ("nodes", self.nodes, str), ("agents", self.agents, Agent), ("roles", self.roles, Role),
            ("propositions", self.propositions, Proposition))
        for what, value, cls in tables:
            if not isinstance(value, Mapping):
                raise SpecError(f"Spec {what} must be a mapping, got {type(value).__name__} "
                                f"{_short(value)}", file=_file_of(self.source))
            want = "a formula string" if cls is str else f"an {cls.__name__}"
            for k, v in value.items():
                if not isinstance(k, str) or not isinstance(v, cls):
                    raise SpecError(f"Spec {what}: entry {_short(k)}: {_short(v)} must map a "
                                    f"string id to {want}", file=_file_of(self.source))

    @property
    def agent_ids(self) -> tuple[str, ...]:
        return tuple(self.agents)

    @property
    def bottom_up(self) -> tuple[str, ...]:
        """Nodes deepest level first: the order in which a step updates them."""
        return tuple(sorted(self.node_ids, key=lambda n: -self.level[n]))

    @property
    def leaves(self) -> tuple[str, ...]:
        return tuple(n for n in self.node_ids if not self.children[n])

    @property
    def depth(self) -> int:
        return max(self.level.values())

    def atoms(self, node: str) -> set[str]:
        """The atomic (non-composite) propositions of ``node``."""
        return {a for a in self.formulas[node].aps if a not in self.nodes}

    @property
    def atomic_propositions(self) -> tuple[str, ...]:
        return tuple(sorted(set().union(*(self.atoms(n) for n in self.node_ids))))

    def bind(self, binding: Mapping[str, str]) -> Spec:
        """This spec with roles replaced by robots: ``<region>_<role>`` becomes ``<region>_<agent>``."""
        if not isinstance(binding, Mapping) or not all(
                isinstance(k, str) and isinstance(v, str) for k, v in binding.items()):
            raise SpecError(f"bind() needs a mapping of role id -> agent id, got "
                            f"{_short(binding)}", file=self.source)
        unknown = set(binding) - set(self.roles)
        if unknown:
            raise SpecError(f"cannot bind unknown role(s) {sorted(unknown)} "
                            f"{did_you_mean(sorted(unknown)[0], self.roles)}", file=self.source)
        missing = set(self.roles) - set(binding)
        if missing:
            raise SpecError(f"binding leaves role(s) {sorted(missing)} without a robot",
                            file=self.source)
        for role, agent in binding.items():
            if agent not in self.agents:
                raise SpecError(f"role {role} bound to unknown agent {agent!r} "
                                f"{did_you_mean(agent, self.agents)}", file=self.source)
        nodes = {}
        for n, f in self.formulas.items():
            sub = {}
            for ap in f.aps:
                region, _, who = ap.partition("_")
                if who in binding:
                    sub[ap] = f"{region}_{binding[who]}"
            nodes[n] = str(f.substitute(sub)) if sub else self.nodes[n]
        props = {k: replace(p, agents=tuple(binding.get(a, a) for a in p.agents))
                 if p.agents else p for k, p in self.propositions.items()}
        return validate(replace(self, nodes=nodes, roles={}, propositions=props,
                                source=None, lines={}))

    def to_dict(self) -> dict[str, Any]:
        """The spec as plain data, in the file format (``load_spec`` reads it back)."""
        d: dict[str, Any] = {"name": self.name}
        if self.instruction:
            d["instruction"] = self.instruction
        if self.map:
            d["map"] = self.map
        if self.agents:
            d["agents"] = {a: {k: v for k, v in vars(g).items() if v is not None}
                           for a, g in self.agents.items()}
        if self.roles:
            d["roles"] = {r: {k: v for k, v in vars(g).items() if v is not None}
                          for r, g in self.roles.items()}
        if self.propositions:
            d["propositions"] = {
                p: {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(q).items()
                    if v not in (None, "")}
                for p, q in self.propositions.items()}
        d["root"] = self.root
        d["nodes"] = dict(self.nodes)
        return d


#: what every ``spec=`` argument takes: a Spec, a shipped name, a path, or the spec as a dict
SpecLike: TypeAlias = Spec | str | Path | Mapping[str, Any]


# ---------------------------------------------------------------------------------------------
# loading


def load_spec(spec: SpecLike, world: MapLike | None = None) -> Spec:
    """Load and validate a spec: a shipped name (``"opp_task1"``), a path, a dict, or a Spec.

    Propositions ``<region>_<agent>`` are checked against ``world`` (a ``WorldMap``), or against
    the map the spec names when ``world`` is None.
    """
    world = _world_arg(world)
    if isinstance(spec, Spec):
        return spec if world is None else validate(spec, world)
    if isinstance(spec, Mapping):
        return _from_data(dict(spec), source=None, lines={}, world=world)
    if not isinstance(spec, str | Path):
        raise SpecError(f"load_spec() needs a spec name, a path, a mapping or a Spec, not "
                        f"{type(spec).__name__} {_short(spec)}")
    path = data.resolve("specs", spec)
    if path is None:
        shown = _short(str(spec), 80)
        raise SpecError(f"no spec file {shown} "
                        f"{did_you_mean(str(spec)[:200], data.shipped('specs'))}")
    try:
        text = yamlsafe.read_text(path)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise SpecError(f"cannot read spec: {e}", file=str(path)) from None
    raw, lines = _read_yaml(text, str(path))
    return _from_data(raw, source=str(path), lines=lines, world=world)


def _world_arg(world: MapLike | None) -> WorldMap | None:
    """``world`` as a WorldMap (a map name or path is loaded), or None."""
    if world is None:
        return None

    if isinstance(world, WorldMap):
        return world
    if isinstance(world, str | Path):
        try:
            return load_map(world)
        except HLTLError as e:
            raise SpecError(f"world: {e}") from None
    raise SpecError(f"world must be a WorldMap or a map name, not {type(world).__name__} "
                    f"{_short(world)}")


def _file_of(source: Any) -> str | None:
    return source if isinstance(source, str) else None


def save_spec(spec: Spec, path: str | Path) -> Path:
    """Write ``spec`` as YAML, atomically (a reader never sees a half-written file).

    The file gets the permissions a plain ``open(path, "w")`` would give it (the user's umask;
    an existing file keeps its mode).
    """
    if not isinstance(spec, Spec):
        raise SpecError(f"save_spec() needs a Spec, not {type(spec).__name__}")
    if not isinstance(path, str | Path):
        raise SpecError(f"save_spec() needs a path, not {type(path).__name__} {_short(path)}")
    path = Path(path)
    text = yaml.safe_dump(spec.to_dict(), sort_keys=False, allow_unicode=True, width=100)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        mode = path.stat().st_mode & 0o7777
    except OSError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _read_yaml(text: str, file: str) -> tuple[dict[str, Any], dict[str, int]]:
    """Parse YAML, keeping the line of every entry under ``nodes`` for error messages.

    Aliases, duplicate keys and nesting deeper than ``yamlsafe.MAX_YAML_DEPTH`` are refused.
    """
    try:
        tree, raw = yamlsafe.load(text)
    except yaml.YAMLError as e:
        problem, line, col = yamlsafe.problem(e)
        where = f" (line {line}, column {col})" if line else ""
        raise SpecError(f"not valid YAML{where}: {problem}", file=file, line=line) from None
    if not isinstance(raw, dict):
        raise SpecError("a spec file must be a YAML mapping with 'root' and 'nodes'", file=file)
    lines: dict[str, int] = {}
    assert tree is not None  # a mapping was read, so the document has a node
    for key, value in tree.value:
        lines[f"@{key.value}"] = key.start_mark.line + 1
        if key.value == "nodes" and isinstance(value, yaml.MappingNode):
            for k, v in value.value:
                lines[str(k.value)] = v.start_mark.line + 1
    return raw, lines


def _from_data(raw: dict[str, Any], source: str | None, lines: dict[str, int],
               world: Any) -> Spec:
    def err(msg: str, key: str | None = None) -> SpecError:
        return SpecError(msg, file=source, line=lines.get(f"@{key}") if key else None)

    found = _Found()
    for k in raw:
        if k not in TOP_KEYS:
            found.add(err(f"unknown key {_short(k)} (allowed: {', '.join(TOP_KEYS)})", str(k)))
    for key in ("root", "nodes"):
        if key not in raw:
            found.add(err(f"missing required key {key!r}"))
    for key in ("name", "instruction", "description", "map", "root"):
        value = raw.get(key)
        if value is not None and not isinstance(value, str):
            found.add(err(f"'{key}' must be a string, got {type(value).__name__} "
                          f"{_short(value)}", key))
    nodes = raw.get("nodes")
    if "nodes" in raw and (not isinstance(nodes, dict) or not nodes):
        found.add(err("'nodes' must map node ids to formulas", "nodes"))
    elif isinstance(nodes, dict) and len(nodes) > MAX_SPEC_NODES:
        found.add(err(f"too many nodes: {len(nodes)} (at most {MAX_SPEC_NODES})", "nodes"))
    elif isinstance(nodes, dict):
        for n, text in nodes.items():
            if not isinstance(n, str) or not ID.match(n):
                found.add(SpecError(f"node id {_short(n)} must match [a-z][a-z0-9_]*",
                                    file=source, line=lines.get(str(n))))
            elif not isinstance(text, str | bool | int):
                found.add(SpecError("a node's formula must be a string", file=source, node=n,
                                    line=lines.get(n)))
    found.check()
    assert isinstance(nodes, dict)  # (found.check raised for missing or malformed nodes)
    spec = Spec(
        name=str(raw.get("name") or (Path(source).stem if source else "spec")),
        root=str(raw["root"]),
        nodes={n: _formula_text(t) for n, t in nodes.items()},
        instruction=str(raw.get("instruction") or "").strip(),
        map=str(raw["map"]) if raw.get("map") else None,
        agents=_table(raw, "agents", Agent, ("start", "type"), err),
        roles=_table(raw, "roles", Role, ("type",), err),
        propositions=_propositions(raw, err),
        source=source,
        lines=lines,
    )
    return validate(spec, world)


def _formula_text(t: Any) -> str:
    if isinstance(t, bool):  # YAML reads a bare `true` as a boolean
        return "true" if t else "false"
    return " ".join(str(t).split())


def _table(raw: dict[str, Any], key: str, cls: type, fields: tuple[str, ...],
           err: Callable[..., SpecError]) -> dict[str, Any]:
    table = raw.get(key) or {}
    if isinstance(table, list) and all(isinstance(x, str) for x in table):
        if len(set(table)) < len(table):
            dup = next(x for x in table if table.count(x) > 1)
            raise err(f"'{key}' lists {dup!r} twice", key)
        table = {x: {} for x in table}  # the list form: ids without fields
    if not isinstance(table, dict):
        raise err(f"'{key}' must be a mapping of ids to {{{', '.join(fields)}}} or a list of "
                  "ids", key)
    if len(table) > MAX_SPEC_AGENTS:
        raise err(f"too many {key}: {len(table)} (at most {MAX_SPEC_AGENTS})", key)
    out = {}
    for name, entry in table.items():
        if not isinstance(name, str) or not ID.match(name) or "_" in name:
            raise err(f"{key[:-1]} id {_short(name)} must match [a-z][a-z0-9]* (no '_': propositions "
                      f"are <region>_<{key[:-1]}>)", key)
        entry = entry or {}
        if not isinstance(entry, dict) or set(entry) - set(fields):
            bad = sorted(set(entry) - set(fields)) if isinstance(entry, dict) else entry
            raise err(f"{key[:-1]} {name}: unknown field {_short(bad)} (allowed: "
                      f"{', '.join(fields)})", key)
        for k, v in entry.items():
            if v is not None and not isinstance(v, str | int) or isinstance(v, bool):
                raise err(f"{key[:-1]} {name}: '{k}' must be a name (a string), got "
                          f"{type(v).__name__} {_short(v)}", key)
        out[name] = cls(**{k: (str(v) if v is not None else None) for k, v in entry.items()})
    return out


def _propositions(raw: dict[str, Any], err: Callable[..., SpecError]) -> dict[str, Proposition]:
    table = raw.get("propositions") or {}
    if not isinstance(table, dict):
        raise err("'propositions' must map names to {region, agents, description}",
                  "propositions")
    if len(table) > MAX_SPEC_PROPOSITIONS:
        raise err(f"too many propositions: {len(table)} (at most {MAX_SPEC_PROPOSITIONS})",
                  "propositions")
    out = {}
    for name, entry in table.items():
        if not isinstance(name, str) or not ID.match(name):
            raise err(f"proposition name {_short(name)} must match [a-z][a-z0-9_]*",
                      "propositions")
        entry = entry or {}
        if isinstance(entry, str):
            entry = {"description": entry}
        allowed = {"region", "agents", "description"}
        if not isinstance(entry, dict) or set(entry) - allowed:
            raise err(f"proposition {name}: allowed fields are region, agents, description",
                      "propositions")
        region, agents = entry.get("region"), entry.get("agents")
        if region is not None and not isinstance(region, str):
            raise err(f"proposition {name}: 'region' must be one region name (a string), got "
                      f"{type(region).__name__} {_short(region)}", "propositions")
        if isinstance(agents, str):
            agents = [agents]
        if agents is not None and not (isinstance(agents, list)
                                       and all(isinstance(a, str) for a in agents)):
            raise err(f"proposition {name}: 'agents' must be an agent id or a list of agent "
                      f"ids, got {type(agents).__name__} {_short(agents)}", "propositions")
        description = entry.get("description")
        if description is not None and not isinstance(description, str):
            raise err(f"proposition {name}: 'description' must be a string, got "
                      f"{_short(description)}", "propositions")
        out[name] = Proposition(region=region, agents=tuple(agents) if agents else None,
                                description=description or "")
    return out


# ---------------------------------------------------------------------------------------------
# validation


class _Found:
    """A spec's errors, collected so that one load reports them all (the first
    ``MAX_ERRORS``, each with its file:line, and how many there were)."""

    def __init__(self) -> None:
        self.errors: list[SpecError] = []
        self.total = 0

    def add(self, e: SpecError) -> None:
        self.total += 1
        if len(self.errors) < MAX_ERRORS:
            self.errors.append(e)

    def check(self) -> None:
        """Raise what was found so far (the checks after this one need it mended)."""
        if self.total:
            raise SpecError.combine(self.errors, self.total)


def _natural(s: str) -> list[int | str]:
    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", s)]


def validate(spec: Spec, world: WorldMap | None = None) -> Spec:
    """Check every rule of docs/semantics.md; return the spec with its tree filled in."""
    file, lines = spec.source, spec.lines

    def err(msg: str, node: str | None = None, column: int | None = None) -> SpecError:
        return SpecError(msg, file=file, node=node, line=lines.get(node) if node else None,
                         column=column)

    def first_column(node: str, name: str) -> int | None:
        pos = atom_positions(spec.nodes[node]).get(name)
        return pos[0][1] if pos else None

    found = _Found()
    formulas: dict[str, Formula] = {}
    for n, text in spec.nodes.items():
        budget.check(f"parsing the {len(spec.nodes)} nodes of the spec")
        try:
            formulas[n] = parse(text)
        except ParseError as e:
            found.add(err(str(e.args[0]).split(": ", 1)[-1] if e.column else str(e), n,
                          e.column or None))
    if spec.root not in spec.nodes:
        found.add(SpecError(f"root {spec.root!r} is not a node "
                            f"{did_you_mean(spec.root, spec.nodes)}", file=file,
                            line=lines.get("@root")))

    # the map, when the spec has one and the caller gave none
    if world is None and spec.map:
        try:
            world = load_map(spec.map)
        except HLTLError as e:
            found.add(SpecError(f"map {spec.map!r}: {e}", file=file, line=lines.get("@map")))
            found.check()  # the propositions cannot be checked without it
    regions = set(world.region_names) if world is not None else set()
    who = set(spec.agents) | set(spec.roles)

    for a, agent in spec.agents.items():
        if agent.start is not None and world is not None and agent.start not in regions:
            found.add(SpecError(f"agent {a} starts in unknown region {agent.start!r} "
                                f"{did_you_mean(agent.start, regions)}", file=file,
                                line=lines.get("@agents")))
    for p, prop in spec.propositions.items():
        if prop.region is not None and world is not None and prop.region not in regions:
            found.add(SpecError(f"proposition {p}: unknown region {prop.region!r} "
                                f"{did_you_mean(prop.region, regions)}", file=file,
                                line=lines.get("@propositions")))
        for a in prop.agents or ():
            if a not in who:
                found.add(SpecError(f"proposition {p}: unknown agent {a!r} "
                                    f"{did_you_mean(a, who)}", file=file,
                                    line=lines.get("@propositions")))
        if p in spec.nodes:
            found.add(SpecError(f"proposition {p} has the name of a node", file=file,
                                line=lines.get("@propositions")))

    # propositions: composite (node ids), declared, or <region>_<agent|role>; one name means
    # one thing (a node or a declared proposition named like a map atom would shadow it)
    known_atoms = set(spec.propositions)
    if world is not None:
        map_atoms = {f"{r}_{a}" for r in regions for a in who}
        for p in spec.propositions:
            if p in map_atoms:
                raise SpecError(f"proposition {p} has the name of a map proposition (robot "
                                f"{p.partition('_')[2]} in region {p.partition('_')[0]}): "
                                "rename it", file=file, line=lines.get("@propositions"))
        for n in spec.nodes:
            if n in map_atoms:
                raise err(f"node id {n} is the name of a map proposition (robot "
                          f"{n.partition('_')[2]} in region {n.partition('_')[0]}), which it "
                          "would shadow: rename the node", n)
        known_atoms |= map_atoms
    children: dict[str, tuple[str, ...]] = {}
    for n, f in formulas.items():
        for ap in sorted(f.aps, key=lambda ap: (first_column(n, ap) or 0, ap)):
            if ap in spec.nodes or ap in known_atoms:
                continue
            region, _, robot = ap.partition("_")
            if world is None and not spec.map:
                hint = ("declare it under 'propositions', or name a map" +
                        f" {did_you_mean(ap, set(spec.nodes) | known_atoms)}")
            elif region in regions and robot:
                hint = f"no robot {robot!r} {did_you_mean(robot, who)}"
            elif robot in who:
                hint = f"no region {region!r} {did_you_mean(region, regions)}"
            else:
                hint = did_you_mean(ap, set(spec.nodes) | known_atoms)
            found.add(err(f"unknown proposition {ap!r}: {hint}", n, first_column(n, ap)))
        kids = [c for c in f.aps if c in spec.nodes]
        children[n] = tuple(sorted(kids, key=_natural))
    if len(formulas) < len(spec.nodes) or spec.root not in spec.nodes:
        found.check()  # the tree's shape needs every node's children and the root

    # tree shape: one parent each, no cycles, everything reachable from the root
    parent: dict[str, str | None] = {spec.root: None}
    for n in sorted(spec.nodes, key=_natural):
        for c in children[n]:
            if c == spec.root:
                found.add(err(f"the root {c} cannot be a child (of {n})", n,
                              first_column(n, c)))
            elif c == n:
                found.add(err(f"node {n} refers to itself", n, first_column(n, c)))
            elif c in parent and parent[c] is not None and parent[c] != n:
                found.add(err(f"node {c} has two parents, {parent[c]} and {n} (each node has "
                              f"exactly one parent)", n, first_column(n, c)))
            else:
                parent[c] = n
    level = {spec.root: 1}
    order: list[str] = []
    stack = [spec.root]
    while stack:
        n = stack.pop()
        order.append(n)
        for c in reversed(children[n]):
            if c in level or parent.get(c) != n:
                continue  # (reported above)
            level[c] = level[n] + 1
            stack.append(c)
    unreached = [n for n in spec.nodes if n not in level]
    if unreached:
        # a cycle among unreached nodes, or nodes no one refers to. Each node's parent chain
        # is walked once overall (``done``), so long chains stay linear.
        done: set[str] = set()
        cyclic: set[str] = set()
        for n in unreached:
            seen: dict[str, int] = {}
            m: str | None = n
            while m is not None and m not in seen and m not in done and m in parent:
                seen[m] = len(seen)
                m = parent[m]
            if m in seen:
                path = list(seen)
                cyc = path[seen[m]:] + [m]
                found.add(err(f"cycle: {' -> '.join(reversed(cyc))}", n))
                cyclic.update(cyc)
            done.update(seen)
        for n in unreached:
            if n not in cyclic and parent.get(n) is None:
                found.add(err(f"node {n} is not reachable from the root {spec.root}", n))

    # co-safe nodes
    for n, f in formulas.items():
        budget.check(f"checking the {len(formulas)} nodes of the spec")
        if not f.is_cosafe():
            found.add(err(f"formula is not co-safe: {f} (H-LTL nodes are built from atoms, "
                          "negated atoms, &, |, X, F, U and M after pushing negations in)", n))
        elif len(f.aps) > MAX_TABLE_APS:  # the monitor steps a node by one table lookup
            found.add(err(f"the formula has {len(f.aps)} propositions; a node may have at most "
                          f"{MAX_TABLE_APS} (its automaton is tabulated over every letter): "
                          "split it into child nodes", n))
    found.check()

    # requirement 3 (warn)
    for n in order:
        same = _composites_at_same_instant(formulas[n].nnf(), set(children[n]))
        if same:
            warnings.warn(str(SpecError(
                f"{same[0]} is conjoined with {same[1]} at the same instant; a child's event is "
                "true at one step only, so this rarely holds (H-LTL requirement 3)",
                file=file, node=n, line=lines.get(n))), SpecWarning, stacklevel=3)

    return replace(spec, formulas=formulas, children=children, parent=parent, level=level,
                   node_ids=tuple(order))


def _composites_at_same_instant(f: Formula, composites: set[str]) -> tuple[str, str] | None:
    """A composite proposition conjoined with another proposition at one instant, if any.

    Only positive literals count: ``t1 & !grocery_r1`` (finish ``t1`` away from grocery) holds
    whenever ``t1`` is done elsewhere, and ``!t2`` is true at almost every instant."""
    for sub in f.subformulas():
        if sub.op == "&":
            lits = [a.name for a in sub.args if a.op == "ap" and a.name is not None]
            comps = [x for x in lits if x in composites]
            if comps and len(lits) > 1:
                other = next(x for x in lits if x != comps[0])
                return comps[0], other
    return None
