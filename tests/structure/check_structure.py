#!/usr/bin/env python3
"""The reviewer's structural checks of docs/architecture.md, as a test.

  check_structure.py SOURCE_DIR

Fails (exit 1, one line per finding) when
  - a file includes a header of a higher layer (geometry → kinematics → cell → problem →
    schedule/evaluator → ga/solvers → io → cli), or headers include each other in a cycle;
  - a file in src/ or include/ has more than 600 lines;
  - a function in src/ has more than 80 lines (from its first line to its closing brace).
"""
import os
import re
import sys

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 80

# Layer of a path relative to the source dir (first match wins).
LAYERS = [
    (r"src/cli/", 7, "cli"),
    (r"(include/cellsched|src)/io/", 6, "io"),
    (r"(include/cellsched|src)/(ga|solvers)/", 5, "ga/solvers"),
    (r"(include/cellsched|src)/(schedule|evaluator|collision|timeline|config_choice|random_key)"
     r"[a-z_]*\.", 4, "schedule/evaluator"),
    (r"(include/cellsched|src)/(problem|generate)\.", 3, "problem"),
    (r"(include/cellsched|src)/(cell|obstacle)\.", 2, "cell"),
    (r"(include/cellsched|src)/kinematics\.", 1, "kinematics"),
    (r"(include/cellsched|src)/(geometry|geometry_shapes|error|parallel|json_pointer|clock)\.", 0, "geometry"),
]
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|else|do|try)\b|^\s*}\s*(else|catch)\b")
SCOPES = re.compile(r"\b(namespace|class|struct|enum|union)\b|^\s*extern\s+\"C\"\s*{|=\s*{$|\[\]\s*{$")


def layer_of(rel):
    for pattern, level, name in LAYERS:
        if re.match(pattern, rel):
            return level, name
    return None


def source_files(root):
    for top in ("include", "src"):
        for dirpath, _, names in os.walk(os.path.join(root, top)):
            for name in sorted(names):
                if name.endswith((".hpp", ".cpp", ".inc", ".h")):
                    yield os.path.relpath(os.path.join(dirpath, name), root)


def includes(root, rel):
    """The project headers `rel` includes, as paths relative to root."""
    found = []
    with open(os.path.join(root, rel), encoding="utf-8") as f:
        for line in f:
            m = re.match(r'\s*#include\s+"([^"]+)"', line)
            if not m:
                continue
            name = m.group(1)
            for candidate in (os.path.join("include", name),
                              os.path.join(os.path.dirname(rel), name)):
                if os.path.exists(os.path.join(root, candidate)):
                    found.append(os.path.normpath(candidate))
                    break
    return found


def check_layers(root, files, graph, problems):
    for rel in files:
        mine = layer_of(rel)
        for dep in graph[rel]:
            theirs = layer_of(dep)
            if mine and theirs and theirs[0] > mine[0]:
                problems.append(f"{rel}: includes {dep} ({theirs[1]}) from the lower layer {mine[1]}")


def check_cycles(graph, problems):
    state = {}

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for dep in graph.get(node, []):
            if state.get(dep) == 1:
                problems.append("include cycle: " + " → ".join(stack[stack.index(dep):] + [dep]))
            elif dep not in state:
                visit(dep, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])


def strip_code(line):
    """The line without strings, character literals and // comments."""
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])*'", "''", line)
    return line.split("//", 1)[0]


def function_lengths(path):
    """(first line, length, head) of each function body at namespace or class scope."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    depth, scope_depths, result = 0, [], []
    in_block_comment, start, head, body_depth = False, None, "", None
    pending = ""
    for number, raw in enumerate(lines, 1):
        line = raw
        if in_block_comment:
            if "*/" not in line:
                continue
            line, in_block_comment = line.split("*/", 1)[1], False
        if "/*" in line and "*/" not in line.split("/*", 1)[1]:
            line, in_block_comment = line.split("/*", 1)[0], True
        code = strip_code(line)
        if code.strip().startswith("#"):
            continue
        for ch in code:
            if ch == "{":
                text = (pending + code[: code.index("{") + 1]).strip()
                opens_function = (body_depth is None and ")" in pending + code and
                                  not CONTROL.search(text) and not SCOPES.search(text))
                if opens_function:
                    start, head, body_depth = pending_start or number, text[:80], depth
                depth += 1
            elif ch == "}":
                depth -= 1
                if body_depth is not None and depth == body_depth:
                    result.append((start, number - start + 1, head))
                    body_depth = None
        stripped = code.strip()
        if body_depth is None:
            if stripped.endswith((";", "}", "{")) or not stripped:
                pending, pending_start = "", None
            else:
                if not pending:
                    pending_start = number
                pending += " " + stripped
        else:
            pending, pending_start = "", None
    return result


pending_start = None


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    files = list(source_files(root))
    graph = {rel: includes(root, rel) for rel in files}
    problems = []
    check_layers(root, files, graph, problems)
    check_cycles(graph, problems)
    for rel in files:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            n = sum(1 for _ in f)
        if n > MAX_FILE_LINES:
            problems.append(f"{rel}: {n} lines (at most {MAX_FILE_LINES})")
        if rel.startswith("src/"):
            for first, length, head in function_lengths(os.path.join(root, rel)):
                if length > MAX_FUNCTION_LINES:
                    problems.append(f"{rel}:{first}: a function of {length} lines "
                                    f"(at most {MAX_FUNCTION_LINES}): {head}")
    for p in problems:
        print(p)
    print(f"structure: {len(files)} files, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
