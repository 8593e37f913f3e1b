#!/usr/bin/env python3
"""Lists the longest functions in stowsim's library and program code.

Usage: /usr/bin/python3 scripts/function_lengths.py [--limit N] [--top K] [DIR ...]
(any python3 will do: standard library only).

A rough brace matcher, the measure issue 36 used: strings, character literals
and comments are blanked, namespace / class / struct / enum / extern "C" bodies
are containers, and every other top-level '{' preceded by a parameter list is a
function whose length is the number of lines from its signature's first line to
its closing brace. Lambdas count inside the function that holds them. A function
in python/ that is PYBIND11_MODULE or a Bind* function (a chain of .def calls)
is a binding table, listed but not held to the limit. Exits 1 if a function other than a binding table is longer
than --limit (default 120), so that it can guard the rule.
"""
import argparse
import os
import re
import sys

DEFAULT_DIRS = ["core", "sim", "perception", "validator", "io", "generator", "eval", "model",
                "apps", "python"]
CONTAINER = re.compile(r'\b(namespace|class|struct|union|enum)\b[^;{}()]*$|extern\s+"C"\s*$')


def blank(text):
    """Replaces the contents of comments, strings and char literals by spaces (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append('"' + re.sub(r"[^\n]", " ", text[i + 1:j - 1]) + '"')
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = blank(open(path, encoding="utf-8").read())
    line_of = [0] * (len(text) + 1)
    line = 1
    for i, c in enumerate(text):
        line_of[i] = line
        if c == "\n":
            line += 1
    stack = []  # (kind, start_line, name)
    stmt_start = 0
    found = []
    for i, c in enumerate(text):
        if c in ";":
            if not any(k == "function" for k, _, _ in stack):
                stmt_start = i + 1
        elif c == "{":
            if any(k in ("function", "other") for k, _, _ in stack):
                stack.append(("inner", 0, ""))
                continue
            head = text[stmt_start:i]
            head_stripped = re.sub(r"\s+", " ", head).strip()
            if CONTAINER.search(head_stripped) or head_stripped.startswith("namespace"):
                stack.append(("container", 0, ""))
                stmt_start = i + 1
            elif "(" in head_stripped and not re.search(r"[=,]\s*$", head_stripped):
                first = stmt_start + len(head) - len(head.lstrip())
                sig = head_stripped.split("(")[0].split()
                name = sig[-1] if sig else "?"
                if head_stripped.startswith("PYBIND11_MODULE"):
                    name = "PYBIND11_MODULE"
                if f"{os.sep}python{os.sep}" in path and re.match(r"(PYBIND11_MODULE|Bind)", name):
                    name += " (binding table)"
                stack.append(("function", line_of[first], name))
            else:
                stack.append(("other", 0, ""))
        elif c == "}":
            if not stack:
                continue
            kind, start, name = stack.pop()
            if kind == "function":
                found.append((line_of[i] - start + 1, path, start, name))
            if not any(k in ("function", "other", "inner") for k, _, _ in stack):
                stmt_start = i + 1
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dirs", nargs="*", default=DEFAULT_DIRS)
    parser.add_argument("--limit", type=int, default=120)
    parser.add_argument("--top", type=int, default=20)
    args = parser.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    found = []
    for d in args.dirs:
        base = d if os.path.isabs(d) else os.path.join(root, d)
        for dirpath, _, files in os.walk(base):
            for f in sorted(files):
                if f.endswith((".cc", ".h")):
                    found += functions(os.path.join(dirpath, f))
    found.sort(key=lambda f: (-f[0], f[1], f[2]))
    over = [f for f in found if f[0] > args.limit and not f[3].endswith("(binding table)")]
    for length, path, start, name in found[:args.top]:
        print(f"{length:5d}  {os.path.relpath(path, root)}:{start}  {name}")
    print(f"{len(found)} functions; {sum(1 for f in found if f[0] > 100)} over 100 lines; "
          f"{len(over)} over the limit {args.limit} (binding tables excepted)")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
