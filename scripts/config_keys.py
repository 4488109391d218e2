#!/usr/bin/env python3
"""Every key of the shipped configs is in the config reference.

config_keys.py REFERENCE.md FOLDER  exits 1 listing each key of a FOLDER/**/*.toml that
REFERENCE.md (the output of `ffmpc config-reference`) does not declare, and each registry entry
(formulation, contact model, cost, task, plant, solver) a config names that the reference does not
list. A key `a[].b` of the reference matches `b` in each table of the array `a`; a segment `<name>`
matches any name. docs/config.md covers configs/ (the built-in plugins); an example's config is
checked against the reference of an ffmpc with the example's plugin installed.
"""
import pathlib
import re
import sys
import tomllib

HEADING = re.compile(r"^### (`\[\[?([^\]]*)\]\]?`|the top level)")
READS = re.compile(r"reads `\[(\[?)([^\]]*)\]\]?`")
ROW = re.compile(r"^\| `([^`]+)` \|")
ENTRY = re.compile(r"^### (\w+) `([^`]+)`")
# The keys that name a registry entry: (path, kind); "cost[]" is every [[cost]] table.
SELECTORS = [(("task", "plugin"), "task"), (("plant", "plugin"), "plant"),
             (("controller", "formulation"), "formulation"), (("controller", "solver"), "solver"),
             (("controller", "contact", "model"), "contact_model"), (("cost[]", "type"), "cost")]


def reference_keys(markdown):
    """The declared key paths, as lists of segments ("cost[]", "weight")."""
    keys = []
    table = None
    for line in markdown.splitlines():
        if m := HEADING.match(line):
            array = line.startswith("### `[[")
            table = (m.group(2) or "") + ("[]" if array else "")
        elif m := READS.search(line):
            table = m.group(2) + ("[]" if m.group(1) else "")
        elif (m := ROW.match(line)) and table is not None:
            path = (table + "." if table else "") + m.group(1)
            keys.append(split(path))
    return keys


def split(path):
    # "task.phase[].cost.<name>.weight" -> ["task", "phase[]", "cost", "<name>", "weight"]
    return [s for s in re.split(r"\.(?![^<]*>)", path) if s]


def entries(markdown):
    return {(m.group(1), m.group(2)) for line in markdown.splitlines() if (m := ENTRY.match(line))}


def named_entries(config):
    """The (kind, name) pairs a parsed config selects."""
    for path, kind in SELECTORS:
        tables = [config]
        for segment in path[:-1]:
            if segment.endswith("[]"):
                tables = [t for table in tables for t in table.get(segment[:-2], [])]
            else:
                tables = [table[segment] for table in tables if isinstance(table.get(segment), dict)]
        for table in tables:
            if isinstance(table.get(path[-1]), str):
                yield kind, table[path[-1]]


def config_keys(value, prefix=()):
    """Every leaf key path of a parsed config, arrays of tables as "name[]"."""
    for key, item in value.items():
        if isinstance(item, dict):
            yield prefix + (key,)
            yield from config_keys(item, prefix + (key,))
        elif isinstance(item, list) and item and all(isinstance(i, dict) for i in item):
            yield prefix + (key,)
            for entry in item:
                yield from config_keys(entry, prefix + (key + "[]",))
        else:
            yield prefix + (key,)


def matches(pattern, segment):
    name = pattern.removesuffix("[]")
    return (pattern == segment or name == segment or
            (name.startswith("<") and name.endswith(">")))


def declared(path, keys):
    """A key is declared, or a table that holds declared keys (its path their prefix)."""
    for k in keys:
        if len(k) >= len(path) and all(matches(a, b) for a, b in zip(k, path)):
            return True
    return False


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    reference = pathlib.Path(sys.argv[1])
    text = reference.read_text()
    keys = reference_keys(text)
    known = entries(text)
    if not keys:
        sys.exit(f"{reference}: no keys found (is it the output of ffmpc config-reference?)")
    missing = []
    for config in sorted(pathlib.Path(sys.argv[2]).rglob("*.toml")):
        with config.open("rb") as f:
            parsed = tomllib.load(f)
        for kind, name in sorted(set(named_entries(parsed)) - known):
            missing.append(f"{config}: {kind} '{name}' is not in {reference} (an out-of-tree "
                           "plugin's? check against the reference of an ffmpc that loads it)")
        for path in sorted(set(config_keys(parsed))):
            if not declared(list(path), keys):
                missing.append(f"{config}: key '{'.'.join(path)}' is not in {reference}")
    for line in missing:
        print(line)
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
