"""Map files: YAML in ``maps/`` that the loader turns into a :class:`~hltl_env.world.WorldMap`.

A map is either a **grid** (a 4-connected lattice of free cells) or a **graph** (named nodes and
edges with integer lengths). Both carry named **regions**: the sets of nodes that atomic
propositions ``<region>_<agent>`` refer to.

Grid form::

    name: supermarket                 # optional; defaults to the file stem
    description: free text            # optional
    grid:
      width: 40                       # x = 0 .. width-1
      height: 15                      # y = 0 .. height-1
      obstacles:                      # rectangles [x0, x1, y0, y1], bounds inclusive
        - [6, 7, 8, 12]
    capacity: 1                       # optional: robots a node holds at once (see below)
    regions:
      grocery:
        cells: [[5, 5, 8, 12], [8, 8, 8, 12]]   # rectangles of free cells, inclusive
        synonyms: [groceries]
      dock:
        nodes: ["2,0", "3,0"]         # or explicit node names

Every free cell is a node named ``"x,y"`` at position ``(x, y)``; nodes are numbered row by row
(``y`` major, then ``x``); each cell is joined to its free left/right/up/down neighbours.

Graph form::

    nodes:                            # name: [x, y]  (drawing position, any numbers)
      dock: [3.5, 2.5]
      j5: [5, 7]
    edges:
      - [dock, j5]                    # length 1
      - [dock, packing, {length: 30}] # integer length k >= 1
    regions:
      dock: {nodes: [dock]}

Nodes are numbered in file order. An edge of length ``k`` becomes a chain of ``k - 1`` unlabelled
**corridor nodes** named ``"a~b:1"`` .. ``"a~b:<k-1>"`` (numbered after the declared nodes, in
edge order, positions interpolated between ``a`` and ``b``), so one environment step is one move
and travel time is plain graph distance.

Both forms:

- ``regions`` maps a region name to ``cells`` (grid form only) and/or ``nodes`` (declared node
  names), plus optional ``synonyms`` (words the LLM pipeline's lexical grounding maps onto the
  region, e.g. ``health: [medicine, pharmacy]``). Region names match ``[a-z][a-z0-9]*`` -- no
  underscores, because a proposition is ``<region>_<agent>``. A region has at least one node; a
  synonym belongs to one region only.
- ``capacity`` (optional, top level) bounds how many robots stand on a node at once: an integer
  >= 1 for every node, or a mapping ``{node name: k}`` (graph form: declared nodes; the others,
  corridor nodes included, stay unlimited). Absent means unlimited (``WorldMap.capacity`` holds
  0 for unlimited; at most ``MAX_CAPACITY``). The envs resolve moves against it and the
  planners plan around it (docs/envs.md).
- A disconnected graph is allowed (``WorldMap.connected`` is then ``False`` and ``dist`` holds
  ``-1`` between components).

Every mistake raises :class:`~hltl_env.errors.MapError` naming the file, the key path and (when
known) the line and column: ``maps/x.yaml: regions.grocery.cells[1], line 9, column 11: cell (6, 8)
is an obstacle``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from hltl_env.errors import MapError, did_you_mean
from hltl_env.world import yamlsafe

REGION_NAME = re.compile(r"[a-z][a-z0-9]*\Z")
TOP_KEYS = ("name", "description", "grid", "nodes", "edges", "regions", "capacity")
GRID_KEYS = ("width", "height", "obstacles")
REGION_KEYS = ("cells", "nodes", "synonyms")
EDGE_KEYS = ("length",)

Path_ = tuple[str | int, ...]

#: Size limits (every table is N x N, so nodes bound memory and load time): nodes after the
#: corridor expansion, regions, grid cells (width x height, obstacles included) and the summed
#: area of all rectangles (obstacles and region cells) in one file.
MAX_MAP_NODES = 2500
MAX_REGIONS = 256
MAX_GRID_CELLS = 250_000
MAX_RECT_AREA = 4_000_000
#: Largest node coordinate (drawing positions; the renderer maps them to pixels) and capacity.
MAX_COORD = 1e9
MAX_CAPACITY = 1_000_000


@dataclass
class MapData:
    """A validated map file before the tables are built: plain lists, node order fixed."""

    name: str
    description: str
    source: str
    node_names: list[str]
    positions: list[tuple[float, float]]
    edges: list[tuple[int, int]]
    regions: dict[str, list[int]]
    synonyms: dict[str, tuple[str, ...]]
    grid: tuple[int, int] | None = None
    corridor: list[bool] = field(default_factory=list)
    blocked: list[list[bool]] | None = None  # grid form: blocked[x][y]
    capacity: list[int] = field(default_factory=list)  # per node; 0 = unlimited


# ---------------------------------------------------------------------------------------------
# YAML with positions


def _compose(text: str, source: str) -> tuple[Any, dict[Path_, tuple[int, int]]]:
    """Parse YAML into plain values plus ``{key path: (line, column)}`` (1-based; a mapping
    entry is placed at its key)."""
    marks: dict[Path_, tuple[int, int]] = {}
    loader = None
    try:
        loader = yamlsafe.StrictLoader(text)  # no aliases, depth-limited; NUL -> ReaderError
        root = loader.get_single_node()

        def conv(node: yaml.Node, path: Path_) -> Any:
            marks.setdefault(path, (node.start_mark.line + 1, node.start_mark.column + 1))
            if isinstance(node, yaml.MappingNode):
                out: dict[Any, Any] = {}
                for knode, vnode in node.value:
                    key = loader.construct_object(knode, deep=True)
                    if isinstance(key, list | dict):
                        raise _err(source, path, marks, "mapping keys must be plain names")
                    # a key's errors point at the key, not at its value
                    kmark = (knode.start_mark.line + 1, knode.start_mark.column + 1)
                    if key in out:
                        marks[(*path, key)] = kmark
                        raise _err(source, (*path, key), marks, f"duplicate key '{key}'")
                    marks[(*path, key)] = kmark
                    out[key] = conv(vnode, (*path, key))
                return out
            if isinstance(node, yaml.SequenceNode):
                return [conv(v, (*path, i)) for i, v in enumerate(node.value)]
            return loader.construct_object(node, deep=True)

        value = None if root is None else conv(root, ())
    except yaml.YAMLError as e:
        problem, line, col = yamlsafe.problem(e)
        where = f", line {line}, column {col}" if line else ""
        raise MapError(f"{source}{where}: YAML syntax error: {problem}") from None
    finally:
        if loader is not None:
            loader.dispose()
    return value, marks


def _fmt_path(path: Path_) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def _err(source: str, path: Path_, marks: dict[Path_, tuple[int, int]], msg: str) -> MapError:
    where = [_fmt_path(path)] if path else []
    for i in range(len(path), -1, -1):  # nearest enclosing node that has a position
        if path[:i] in marks:
            line, col = marks[path[:i]]
            where.append(f"line {line}, column {col}")
            break
    return MapError(f"{source}: {', '.join(where)}: {msg}" if where else f"{source}: {msg}")


# ---------------------------------------------------------------------------------------------
# Validation


class _Checker:
    """Validates one parsed file; every error names file, key path, line and column."""

    def __init__(self, source: str, marks: dict[Path_, tuple[int, int]]):
        self.source, self.marks = source, marks
        self.area = 0  # cells covered by the rectangles read so far

    def nodes_limit(self, path: Path_, count: int, what: str) -> None:
        if count > MAX_MAP_NODES:
            raise self.fail(path, f"{what}: {count} nodes, more than {MAX_MAP_NODES} (the limit "
                                  "of a map's nodes, corridor nodes included)")

    def fail(self, path: Path_, msg: str) -> MapError:
        return _err(self.source, path, self.marks, msg)

    def mapping(self, value: Any, path: Path_, allowed: tuple[str, ...]) -> dict[Any, Any]:
        if not isinstance(value, dict):
            raise self.fail(path, f"expected a mapping with keys {', '.join(allowed)}, "
                                  f"got {_kind(value)}")
        for key in value:
            if key not in allowed:
                raise self.fail((*path, key), f"unknown key '{key}' (allowed: {', '.join(allowed)})")
        return value

    def seq(self, value: Any, path: Path_, what: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(path, f"expected a list of {what}, got {_kind(value)}")
        return value

    def integer(self, value: Any, path: Path_, what: str, minimum: int | None = None,
                maximum: int | None = None) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.fail(path, f"{what} must be an integer, got {_short(value)}")
        if minimum is not None and value < minimum:
            raise self.fail(path, f"{what} must be >= {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise self.fail(path, f"{what} must be <= {maximum}, got {_short(value)}")
        return value

    def text(self, value: Any, path: Path_, what: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f"{what} must be a non-empty string, got {value!r}")
        return value

    def rect(self, value: Any, path: Path_, w: int, h: int) -> tuple[int, int, int, int]:
        if not isinstance(value, list) or len(value) != 4:
            raise self.fail(path, f"a rectangle is [x0, x1, y0, y1], got {value!r}")
        x0, x1, y0, y1 = (self.integer(v, (*path, i), "a rectangle bound")
                          for i, v in enumerate(value))
        if x0 > x1 or y0 > y1:
            raise self.fail(path, f"empty rectangle {value} (need x0 <= x1 and y0 <= y1)")
        if x0 < 0 or y0 < 0 or x1 >= w or y1 >= h:
            raise self.fail(path, f"rectangle {value} is out of bounds "
                                  f"(x in 0..{w - 1}, y in 0..{h - 1})")
        self.area += (x1 - x0 + 1) * (y1 - y0 + 1)
        if self.area > MAX_RECT_AREA:
            raise self.fail(path, f"the rectangles cover more than {MAX_RECT_AREA} cells in "
                                  "total (the limit); merge overlapping rectangles")
        return x0, x1, y0, y1


def _kind(value: Any) -> str:
    return {dict: "a mapping", list: "a list", str: "a string", type(None): "nothing"}.get(
        type(value), f"{type(value).__name__} {_short(value)}")


def _short(value: Any, limit: int = 60) -> str:
    r = repr(value)
    return r if len(r) <= limit else r[:limit - 3] + "..."


def parse_map(data: Any, source: str = "<map>", marks: dict[Path_, tuple[int, int]] | None = None
              ) -> MapData:
    """Validate a parsed map document (a dict as in the module docstring) into :class:`MapData`."""
    if not isinstance(source, str):
        raise MapError(f"parse_map(): source must be a string, got {_short(source)}")
    if marks is not None and not isinstance(marks, dict):
        raise MapError(f"{source}: parse_map(): marks must be a dict, got {_short(marks)}")
    c = _Checker(source, marks or {})
    top = c.mapping(data, (), TOP_KEYS)
    default_name = Path(source).stem if source.endswith((".yaml", ".yml")) else "map"
    name = c.text(top.get("name", default_name), ("name",), "name")
    description = top.get("description", "")
    if not isinstance(description, str):
        raise c.fail(("description",), f"description must be a string, got "
                                       f"{_short(description)}")
    if ("grid" in top) == ("nodes" in top):
        raise c.fail((), "a map needs exactly one of 'grid' (grid form) or 'nodes' (graph form)")
    if "grid" in top:
        if "edges" in top:
            raise c.fail(("edges",), "'edges' belongs to the graph form; a grid's edges are implied")
        md = _parse_grid(c, top["grid"])
    else:
        md = _parse_graph(c, top["nodes"], top.get("edges", []))
    md.name, md.description, md.source = name, description, source
    _parse_regions(c, top.get("regions", {}), md)
    md.capacity = _parse_capacity(c, top.get("capacity"), md)
    return md


def _parse_capacity(c: _Checker, cap: Any, md: MapData) -> list[int]:
    """Per node, how many robots it holds at once (0 = unlimited)."""
    n = len(md.node_names)
    if cap is None:
        return [0] * n
    if not isinstance(cap, dict):
        return [c.integer(cap, ("capacity",), "capacity", 1, MAX_CAPACITY)] * n
    out = [0] * n
    index = {name: i for i, name in enumerate(md.node_names) if not md.corridor[i]}
    for name, k in cap.items():
        if name not in index:
            what = "not a free cell" if md.grid else "unknown node"
            raise c.fail(("capacity", name), f"{what} {_short(name)} "
                                             f"{did_you_mean(str(name), index)}")
        out[index[name]] = c.integer(k, ("capacity", name), "capacity", 1, MAX_CAPACITY)
    return out


def _parse_grid(c: _Checker, grid: Any) -> MapData:
    g = c.mapping(grid, ("grid",), GRID_KEYS)
    for key in ("width", "height"):
        if key not in g:
            raise c.fail(("grid",), f"missing key '{key}'")
    w = c.integer(g["width"], ("grid", "width"), "width", 1)
    h = c.integer(g["height"], ("grid", "height"), "height", 1)
    if w * h > MAX_GRID_CELLS:
        raise c.fail(("grid",), f"a {w} x {h} grid has {w * h} cells, more than "
                                f"{MAX_GRID_CELLS} (the limit of width x height)")
    grid = np.zeros((w, h), dtype=bool)
    for i, r in enumerate(c.seq(g.get("obstacles", []), ("grid", "obstacles"), "rectangles")):
        x0, x1, y0, y1 = c.rect(r, ("grid", "obstacles", i), w, h)
        grid[x0:x1 + 1, y0:y1 + 1] = True
    free = int(w * h - grid.sum())
    if not free:
        raise c.fail(("grid", "obstacles"), "the obstacles cover the whole grid")
    c.nodes_limit(("grid",), free, f"a {w} x {h} grid with {free} free cells")
    blocked = grid.tolist()
    cells = [(x, y) for y in range(h) for x in range(w) if not blocked[x][y]]
    index = {cell: i for i, cell in enumerate(cells)}
    edges = []
    for (x, y), i in index.items():
        for nb in ((x + 1, y), (x, y + 1)):
            if nb in index:
                edges.append((i, index[nb]))
    md = MapData("", "", "", [f"{x},{y}" for x, y in cells],
                 [(float(x), float(y)) for x, y in cells], edges, {}, {}, (w, h),
                 [False] * len(cells), blocked)
    return md


def _parse_graph(c: _Checker, nodes: Any, edges: Any) -> MapData:
    if not isinstance(nodes, dict) or not nodes:
        raise c.fail(("nodes",), f"expected a mapping of node name -> [x, y], got {_kind(nodes)}")
    names: list[str] = []
    pos: list[tuple[float, float]] = []
    c.nodes_limit(("nodes",), len(nodes), f"{len(nodes)} declared nodes")
    for name, p in nodes.items():
        if not isinstance(name, str) or not name:
            raise c.fail(("nodes", name), f"node names must be strings, got {_short(name)}")
        ok = (isinstance(p, list) and len(p) == 2
              and all(isinstance(v, int | float) and not isinstance(v, bool) for v in p))
        if not ok:
            raise c.fail(("nodes", name), f"a node's position is [x, y] (numbers), got "
                                          f"{_short(p)}")
        if not all(math.isfinite(v) and abs(v) <= MAX_COORD for v in p):
            raise c.fail(("nodes", name), f"a node's position must be finite numbers of at "
                                          f"most {MAX_COORD:g} in size, got {_short(p)}")
        names.append(name)
        pos.append((float(p[0]), float(p[1])))
    index = {n: i for i, n in enumerate(names)}
    corridor = [False] * len(names)
    out_edges: list[tuple[int, int]] = []
    seen: dict[frozenset[int], int] = {}
    for i, e in enumerate(c.seq(edges, ("edges",), "edges [a, b] or [a, b, {length: k}]")):
        path = ("edges", i)
        if not isinstance(e, list) or len(e) not in (2, 3):
            raise c.fail(path, f"an edge is [a, b] or [a, b, {{length: k}}], got {_short(e)}")
        for j in (0, 1):
            if not isinstance(e[j], str):
                raise c.fail((*path, j), f"an edge joins two node names (strings), got "
                                         f"{_short(e[j])}")
            if e[j] not in index:
                raise c.fail((*path, j), f"unknown node '{e[j]}' in edge "
                                         f"{did_you_mean(str(e[j]), names)}")
        a, b = e[0], e[1]
        if a == b:
            raise c.fail(path, f"edge [{a}, {a}] is a self-loop")
        key = frozenset((a, b))
        if key in seen:
            raise c.fail(path, f"duplicate edge [{a}, {b}] (first given as edges[{seen[key]}])")
        seen[key] = i
        length = 1
        if len(e) == 3:
            attrs = c.mapping(e[2], (*path, 2), EDGE_KEYS)
            length = c.integer(attrs.get("length", 1), (*path, 2, "length"), "edge length", 1)
        c.nodes_limit(path, len(names) + length - 1,
                      f"with the corridor nodes of this edge (length {length}) the map has")
        chain = [index[a]]
        for k in range(1, length):
            cname = f"{a}~{b}:{k}"
            if cname in index:
                raise c.fail(path, f"corridor node name '{cname}' clashes with a declared node")
            t = k / length
            (xa, ya), (xb, yb) = pos[index[a]], pos[index[b]]
            index[cname] = len(names)
            names.append(cname)
            pos.append((xa + t * (xb - xa), ya + t * (yb - ya)))
            corridor.append(True)
            chain.append(index[cname])
        chain.append(index[b])
        out_edges.extend(zip(chain, chain[1:], strict=False))
    return MapData("", "", "", names, pos, out_edges, {}, {}, None, corridor)


def _parse_regions(c: _Checker, regions: Any, md: MapData) -> None:
    if not isinstance(regions, dict):
        raise c.fail(("regions",), f"expected a mapping of region name -> "
                                   f"{{cells|nodes, synonyms}}, got {_kind(regions)}")
    index = {n: i for i, n in enumerate(md.node_names) if not md.corridor[i]}
    claimed: dict[str, str] = {}
    if len(regions) > MAX_REGIONS:
        raise c.fail(("regions",), f"{len(regions)} regions, more than {MAX_REGIONS} (the "
                                   "limit)")
    cell_index = None
    if md.grid is not None:
        w, h = md.grid
        cell_index = np.full((w, h), -1, dtype=np.int64)
        for i, name in enumerate(md.node_names):
            x, y = map(int, name.split(","))
            cell_index[x, y] = i
    for rname, spec in regions.items():
        path: Path_ = ("regions", rname)
        if not isinstance(rname, str) or not REGION_NAME.match(rname):
            raise c.fail(path, f"region name {rname!r} must match [a-z][a-z0-9]* (lower case, "
                               "no underscores: propositions are <region>_<agent>)")
        r = c.mapping(spec, path, REGION_KEYS)
        members: set[int] = set()
        if "cells" in r:
            if md.grid is None:
                raise c.fail((*path, "cells"), "'cells' needs the grid form; use 'nodes'")
            w, h = md.grid
            assert cell_index is not None
            for i, rect in enumerate(c.seq(r["cells"], (*path, "cells"), "rectangles")):
                x0, x1, y0, y1 = c.rect(rect, (*path, "cells", i), w, h)
                sub = cell_index[x0:x1 + 1, y0:y1 + 1]
                bad = np.argwhere(sub.T < 0)  # rows (y, x), in y-major order
                if bad.size:
                    y, x = (int(v) for v in bad[0])
                    raise c.fail((*path, "cells", i), f"cell ({x0 + x}, {y0 + y}) is an obstacle")
                members.update(sub.ravel().tolist())
        if "nodes" in r:
            for i, n in enumerate(c.seq(r["nodes"], (*path, "nodes"), "node names")):
                if not isinstance(n, str):
                    raise c.fail((*path, "nodes", i), f"a region's nodes are node names "
                                                      f"(strings), got {_short(n)}")
                if n not in index:
                    hint = "" if md.grid else f" {did_you_mean(str(n), index)}"
                    what = "not a free cell" if md.grid else "unknown node"
                    raise c.fail((*path, "nodes", i), f"{what} '{n}'{hint}")
                members.add(index[n])
        if not members:
            raise c.fail(path, "a region needs at least one node (give 'cells' or 'nodes')")
        syns = []
        for i, s in enumerate(c.seq(r.get("synonyms", []), (*path, "synonyms"), "words")):
            s = c.text(s, (*path, "synonyms", i), "a synonym").strip()
            for word in (s, s.lower()):
                if word in regions and word != rname or claimed.get(word, rname) != rname:
                    other = claimed.get(word, word)
                    raise c.fail((*path, "synonyms", i),
                                 f"synonym '{s}' already names region '{other}'")
            claimed[s.lower()] = rname
            syns.append(s)
        md.regions[rname] = sorted(members)
        md.synonyms[rname] = tuple(syns)


def read_map(path: str | Path) -> MapData:
    """Read and validate a map file; YAML syntax errors carry line and column."""
    if not isinstance(path, str | Path):
        raise MapError(f"read_map() needs a path, not {type(path).__name__} {_short(path)}")
    path = Path(path)
    source = str(path)
    try:
        text = yamlsafe.read_text(path)
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise MapError(f"{source}: cannot read map file: {e}") from None
    data, marks = _compose(text, source)
    return parse_map(data, source, marks)
