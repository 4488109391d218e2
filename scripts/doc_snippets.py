#!/usr/bin/python3
"""The code that docs/ shows from examples/, kept equal to the files.

  scripts/doc_snippets.py --check [DOC ...]    exit 1 naming each stale block
  scripts/doc_snippets.py --update [DOC ...]   rewrite them from the files

A block is
  <!-- file: examples/plane_barrier/plane_barrier.cpp -->
  ```cpp
  ...the file's text...
  ```
with the path relative to the repository; DOC defaults to every docs/tutorials/*.md.
"""
import glob
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BLOCK = re.compile(r"(<!-- file: (\S+) -->\n```[a-z]*\n)(.*?)(```\n)", re.S)


def main(argv):
    if len(argv) < 2 or argv[1] not in ("--check", "--update"):
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    docs = argv[2:] or sorted(glob.glob(os.path.join(ROOT, "docs", "tutorials", "*.md")))
    stale = 0
    for doc in docs:
        with open(doc) as f:
            text = f.read()

        def fill(m):
            nonlocal stale
            with open(os.path.join(ROOT, m.group(2))) as f:
                code = f.read()
            if code != m.group(3):
                stale += 1
                if argv[1] == "--check":
                    print(f"{doc}: the block of {m.group(2)} differs from the file: run "
                          "scripts/doc_snippets.py --update", file=sys.stderr)
            return m.group(1) + code + m.group(4)
        new = BLOCK.sub(fill, text)
        if argv[1] == "--update" and new != text:
            with open(doc, "w") as f:
                f.write(new)
    return 1 if stale and argv[1] == "--check" else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
