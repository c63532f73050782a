#!/usr/bin/env python3
"""The layering rules, checked on the sources (scripts/check.sh runs it).

- tandem-core is pure: its sources name no other Tandem crate.
- No import circle among the top-level modules of server/src and ui/src
  (a module is a file `x.rs` or a folder `x/`; an edge is a `crate::x`
  path used anywhere in it).
- In the server, the doors (REST in `api`, the Foxglove port in
  `foxglove`, the ROS 2 participant in `ros2`) reach the loop through the operator layer (`operator`): no
  door imports another door, and no module but the composition root
  (`server`, the crate root) imports a door.

Prints every broken rule with the file and line that breaks it and exits
non-zero if there is one.
"""

import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The server's doors into the loop, and who may wire them together.
DOORS = {"api", "foxglove", "ros2"}
COMPOSITION = {"server", "(root)"}

CRATE_PATH = re.compile(r"\bcrate::(\{[^;]*?\}|[a-z_][a-z0-9_]*)", re.S)
COMMENT = re.compile(r"//[^\n]*")


def top_level(rel):
    head = rel.split(os.sep)[0]
    name = head[:-3] if head.endswith(".rs") else head
    return "(root)" if name in ("lib", "main") else name


def braced_heads(group):
    """The first segment of each path in a `{a, b::c, d::{e}}` group."""
    depth, token, heads = 0, "", []
    for ch in group[1:-1]:
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif ch == "," and depth == 0:
            heads.append(token)
            token = ""
            continue
        token += ch
    heads.append(token)
    return [h.strip().split("::")[0].strip() for h in heads if h.strip()]


def edges(src):
    """{module: {used module: (file, line)}} for the crate at `src`."""
    found = {}
    for folder, _, files in os.walk(src):
        for name in sorted(files):
            if not name.endswith(".rs"):
                continue
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, src)
            here = top_level(rel)
            with open(path, encoding="utf-8") as f:
                lines = f.read().split("\n")
            for number, line in enumerate(lines, 1):
                code = COMMENT.sub("", line)
                for m in CRATE_PATH.finditer(code):
                    target = m.group(1)
                    heads = braced_heads(target) if target.startswith("{") else [target]
                    for t in heads:
                        if t and t != here and t != "self":
                            found.setdefault(here, {}).setdefault(
                                t, (os.path.relpath(path, ROOT), number)
                            )
            # Grouped imports spanning lines: `use crate::{\n a,\n b,\n};`
            text = COMMENT.sub("", "\n".join(lines))
            for m in re.finditer(r"\bcrate::(\{.*?\});", text, re.S):
                for t in braced_heads(m.group(1)):
                    if t and t != here and t != "self":
                        number = text[: m.start()].count("\n") + 1
                        found.setdefault(here, {}).setdefault(
                            t, (os.path.relpath(path, ROOT), number)
                        )
    return found


def cycles(graph):
    """Every elementary circle, once each, as a list of modules."""
    out, seen = [], set()

    def walk(start, node, trail):
        for nxt in sorted(graph.get(node, {})):
            if nxt == start:
                circle = trail[:]
                key = frozenset(circle)
                if key not in seen:
                    seen.add(key)
                    out.append(circle)
            elif nxt not in trail and nxt > start:
                walk(start, nxt, trail + [nxt])

    for start in sorted(graph):
        walk(start, start, [start])
    return out


def main():
    broken = []
    core = os.path.join(ROOT, "core", "src")
    for folder, _, files in os.walk(core):
        for name in files:
            if name.endswith(".rs"):
                path = os.path.join(folder, name)
                with open(path, encoding="utf-8") as f:
                    for number, line in enumerate(f, 1):
                        if re.search(r"\btandem_(server|ui|web|standins)\b", COMMENT.sub("", line)):
                            broken.append(
                                f"{os.path.relpath(path, ROOT)}:{number}: tandem-core names another "
                                "Tandem crate (core is pure: DESIGN §2)"
                            )
    for crate in ("server", "ui"):
        graph = edges(os.path.join(ROOT, crate, "src"))
        for circle in cycles(graph):
            hops = []
            for a, b in zip(circle, circle[1:] + circle[:1]):
                file, line = graph[a][b]
                hops.append(f"  {a} -> {b} ({file}:{line})")
            broken.append(f"{crate}/src: import circle {' -> '.join(circle + circle[:1])}\n" + "\n".join(hops))
        if crate != "server":
            continue
        for module, used in sorted(graph.items()):
            for door in sorted(DOORS & used.keys()):
                if module in COMPOSITION:
                    continue
                file, line = used[door]
                who = "door" if module in DOORS else "module"
                broken.append(
                    f"{file}:{line}: the {who} `{module}` imports the door `{door}` "
                    "(every door reaches the loop through `operator`; only the server's "
                    "assembly wires doors)"
                )
    for b in broken:
        print(b, file=sys.stderr)
    if broken:
        print(f"{len(broken)} layering rule(s) broken", file=sys.stderr)
        return 1
    print("layers: core pure; no import circle in server/src or ui/src; doors through the operator layer")
    return 0


if __name__ == "__main__":
    sys.exit(main())
