#!/usr/bin/env python3
"""Source rules that a compiler does not check, run by ctest (label "source"):

  layers     core/<concept>/ includes only its own concept and the concepts it
             links (the DEPS of illum_concept_library in core/CMakeLists.txt,
             followed through), so no concept includes one above it and the
             concept graph has no cycle; no cycle among core's files either.
  functions  no function body in core/ longer than --max-lines (80) lines,
             but those listed in --allow (being rewritten by another issue).
  skips      no test in tests/ declines to run with a raw GTEST_SKIP: it goes
             through tests/support/skip_or_fail.h, which fails under CI.

Usage: check_sources.py SOURCE_DIR [--max-lines N] [--allow FILE:FUNCTION ...]
Exit status 1 with one line per violation, naming the file and line."""
import argparse
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"(core/[^"]+)"', re.M)
CONCEPT_LIB = re.compile(r"illum_concept_library\((\w+)(?:\s+DEPS([^)]*))?\)")


def concept_deps(root):
    """{concept: set of concepts it links}, from core/CMakeLists.txt."""
    with open(os.path.join(root, "core", "CMakeLists.txt"), encoding="utf-8") as f:
        text = f.read()
    deps = {}
    for name, dep_text in CONCEPT_LIB.findall(text):
        deps[name] = {d[len("illum_"):] for d in (dep_text or "").split() if d.startswith("illum_")}
    return deps


def closure(deps, concept):
    seen, todo = set(), [concept]
    while todo:
        for d in deps.get(todo.pop(), ()):
            if d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


def find_cycle(graph):
    """One cycle of a {node: iterable of nodes} graph as a list, or None."""
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def core_files(root):
    for dirpath, _dirs, files in os.walk(os.path.join(root, "core")):
        for name in sorted(files):
            if name.endswith((".h", ".cpp")):
                path = os.path.join(dirpath, name)
                yield os.path.relpath(path, root).replace(os.sep, "/"), path


def check_layers(root):
    problems = []
    deps = concept_deps(root)
    cycle = find_cycle(deps)
    if cycle:
        problems.append("core/CMakeLists.txt: the concept libraries link in a cycle: " + " -> ".join(cycle))
    allowed = {c: closure(deps, c) | {c} for c in deps}
    graph = {}
    for rel, path in core_files(root):
        concept = rel.split("/")[1]
        with open(path, encoding="utf-8") as f:
            text = f.read()
        graph[rel] = set()
        for m in INCLUDE.finditer(text):
            target = m.group(1)
            line = text.count("\n", 0, m.start()) + 1
            graph[rel].add(target)
            other = target.split("/")[1]
            if concept not in allowed:
                problems.append("%s:%d: concept %s is not an illum_concept_library in core/CMakeLists.txt"
                                % (rel, line, concept))
            elif other not in allowed[concept]:
                problems.append("%s:%d: includes %s, but core/%s does not link illum_%s (a layer above it, "
                                "or a cycle)" % (rel, line, target, concept, other))
    cycle = find_cycle(graph)
    if cycle:
        problems.append("include cycle in core/: " + " -> ".join(cycle))
    return problems


def strip_code(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b[^;{}()]*$|extern\s+\"\"\s*$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch|do|else|try)\s*$")
FUNCTION_HEAD = re.compile(r"(~?[\w:<>]+|operator\s*\S+)\s*\([^;{}]*\)[\w\s:&*<>,()\->\[\]=]*$", re.S)


def long_functions(text, max_lines):
    """(name, first line, length) of each function body over max_lines lines."""
    code = strip_code(text)
    found, stack, start = [], [], 0  # stack: kind of each open brace
    for i, c in enumerate(code):
        if c == "{":
            head = code[start:i]
            in_function = any(entry[0] == "function" for entry in stack)
            if in_function:
                kind = "block"
            elif SCOPE.search(head.strip()) or head.strip().endswith("="):
                kind = "scope" if SCOPE.search(head.strip()) else "block"
            elif CONTROL.search(head.strip()):
                kind = "block"
            else:
                m = FUNCTION_HEAD.search(head.strip())
                kind = "function" if m else "block"
            line = code.count("\n", 0, i) + 1
            stack.append((kind, line, head.strip().split("(")[0].split()[-1:] if kind == "function" else None))
            start = i + 1
        elif c == "}":
            if stack:
                kind, line, name = stack.pop()
                if kind == "function":
                    length = code.count("\n", 0, i) + 1 - line + 1
                    if length > max_lines:
                        found.append(((name or ["?"])[0], line, length))
            start = i + 1
        elif c == ";":
            start = i + 1
    return found


def check_functions(root, max_lines, allow):
    problems = []
    for rel, path in core_files(root):
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for name, line, length in long_functions(text, max_lines):
            if "%s:%s" % (rel, name) in allow:
                continue
            problems.append("%s:%d: function %s is %d lines (at most %d: split it at its stages)"
                            % (rel, line, name, length, max_lines))
    return problems


def check_skips(root):
    problems = []
    tests = os.path.join(root, "tests")
    for dirpath, _dirs, files in os.walk(tests):
        if os.path.relpath(dirpath, tests).split(os.sep)[0] == "support":
            continue
        for name in sorted(files):
            if not name.endswith((".cpp", ".h")):
                continue
            path = os.path.join(dirpath, name)
            with open(path, encoding="utf-8") as f:
                code = strip_code(f.read())
            for m in re.finditer(r"\bGTEST_SKIP\b", code):
                line = code.count("\n", 0, m.start()) + 1
                problems.append("%s:%d: GTEST_SKIP passes under CI: use ILLUM_SKIP_OR_FAIL "
                                "(tests/support/skip_or_fail.h)" % (os.path.relpath(path, root), line))
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("root")
    parser.add_argument("--max-lines", type=int, default=80)
    parser.add_argument("--allow", nargs="*", default=[], help="core/path.cpp:function exempt from --max-lines")
    parser.add_argument("--only", choices=("layers", "functions", "skips"))
    args = parser.parse_args()
    checks = {"layers": lambda: check_layers(args.root),
              "functions": lambda: check_functions(args.root, args.max_lines, set(args.allow)),
              "skips": lambda: check_skips(args.root)}
    problems = []
    for name, check in checks.items():
        if args.only in (None, name):
            problems += check()
    for p in problems:
        print(p)
    print("check_sources: %d problem(s)" % len(problems))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
