#!/usr/bin/env python3
"""Lists the functions of src/ longer than a limit (default 120 lines), longest first.

A function runs from its `fn` line to the brace that closes its body (braces in strings,
characters and comments are skipped). Usage: scripts/long_functions.py [LIMIT] [DIR]
"""
import os
import re
import sys

LIMIT = int(sys.argv[1]) if len(sys.argv) > 1 else 120
ROOT = sys.argv[2] if len(sys.argv) > 2 else "src"
FN = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?fn\s+(\w+)")


def code_only(line):
    """The line without string/char literals and // comments (good enough for brace counts)."""
    line = re.sub(r'r#*"[^"]*"#*', '""', line)
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split("//")[0]


def functions(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    out = []
    for i, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        depth, opened = 0, False
        for j in range(i, len(lines)):
            text = code_only(lines[j])
            if not opened and ";" in text and "{" not in text:
                break  # a declaration without a body
            for ch in text:
                if ch == "{":
                    depth += 1
                    opened = True
                elif ch == "}":
                    depth -= 1
            if opened and depth <= 0:
                out.append((j - i + 1, path, i + 1, m.group(6)))
                break
    return out


found = []
for base, _, files in os.walk(ROOT):
    for f in files:
        if f.endswith(".rs"):
            found += functions(os.path.join(base, f))
long = sorted((f for f in found if f[0] > LIMIT), reverse=True)
for n, path, line, name in long:
    print(f"{n:5} {path}:{line} {name}")
sys.exit(1 if long else 0)
