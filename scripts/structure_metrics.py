#!/usr/bin/env python3
"""Structure figures of the production code (issue 23): the largest files, the longest
functions, and how many files spell a given word.

    scripts/structure_metrics.py [--repo DIR] [--top N] [--spell WORD ...]

A function is a brace block opened after a closing parenthesis (with an optional const,
noexcept, override or trailing return type) directly inside a namespace, class or struct
block, or at file level: the member functions and free functions, not the lambdas or the
control blocks within them. Comments and string literals are blanked first.
"""
import argparse
import pathlib
import re
import sys

PRODUCTION = ["engine", "sched", "store", "sweeps", "analysis", "server", "cli"]
SOURCE = {".cpp", ".hpp"}
SPELL_FOLDERS = PRODUCTION + ["web", "bench"]
SPELL_SUFFIXES = {".cpp", ".hpp", ".js", ".py"}


def blank(text):
    """Comments and string/char literals replaced by spaces, newlines kept."""
    pattern = re.compile(r'//[^\n]*|/\*.*?\*/|R"(?P<d>[^(]*)\(.*?\)(?P=d)"|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'',
                         re.S)
    return pattern.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)


def functions(text):
    """(first line, line count, header) of every outermost function body."""
    code = blank(text)
    found, stack = [], []  # stack of (kind, start offset)
    for k, c in enumerate(code):
        if c == "{":
            head = code[max(0, k - 400):k]
            tail = head[head.rfind(";") + 1:] if ";" in head else head
            tail = tail[max(tail.rfind("}"), tail.rfind("{")) + 1:]
            enclosing_ok = all(entry[0] == "scope" for entry in stack)
            is_scope = re.search(r"\b(namespace|class|struct|union|enum)\b[^()]*$|extern\s*\"?\s*$", tail) is not None
            is_function = (re.search(r"\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>,\s*&]+|\s)*$", tail)
                           is not None and re.search(r"\b(if|for|while|switch|catch)\s*\(", tail.split("\n")[-1]) is None
                           and "=" not in tail.split(")")[-1] and not re.search(r"\]\s*\([^)]*\)[^)]*$", tail))
            kind = "scope" if is_scope else ("function" if is_function and enclosing_ok else "block")
            stack.append((kind, k, tail.strip().split("\n")[-1][:90]))
        elif c == "}" and stack:
            kind, start, header = stack.pop()
            if kind == "function":
                first = code.count("\n", 0, start) + 1
                found.append((first, code.count("\n", start, k) + 1, header))
    return found


def production_files(repo, folders, suffixes):
    for folder in folders:
        base = repo / folder
        if base.is_dir():
            for path in sorted(base.rglob("*")):
                if path.suffix in suffixes and "node_modules" not in path.parts and "vendor" not in path.parts \
                        and "tests" not in path.parts and path.is_file():
                    yield path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repo", default=".", help="the checkout to measure (default: .)")
    parser.add_argument("--top", type=int, default=5, help="how many files and functions to list")
    parser.add_argument("--spell", nargs="*", default=[], help="words whose spelling files are counted")
    parser.add_argument("--literal", nargs="*", default=[],
                        help="words whose files are counted where they stand as a string literal ('w' or \"w\")")
    args = parser.parse_args()
    repo = pathlib.Path(args.repo)
    files = list(production_files(repo, PRODUCTION, SOURCE))
    if not files:
        sys.exit(f"no production sources under {repo}")
    sizes = sorted(((p.read_text().count("\n"), p) for p in files), reverse=True)
    print(f"production C++ files: {len(files)}, lines: {sum(s for s, _ in sizes)}")
    print("largest files:")
    for lines, path in sizes[:args.top]:
        print(f"  {lines:5d}  {path.relative_to(repo)}")
    every = [(n, p, first, head) for p in files for first, n, head in functions(p.read_text())]
    every.sort(key=lambda f: f[0], reverse=True)
    print("longest functions:")
    for n, path, first, head in every[:args.top]:
        print(f"  {n:5d}  {path.relative_to(repo)}:{first}  {head}")
    print(f"functions over 150 lines: {sum(1 for f in every if f[0] > 150)}; files over 500 lines: "
          f"{sum(1 for s, _ in sizes if s > 500)}")
    for word in args.spell:
        spelled = [p for p in production_files(repo, SPELL_FOLDERS, SPELL_SUFFIXES)
                   if re.search(r"\b" + re.escape(word) + r"\b", p.read_text())]
        print(f"files spelling {word!r}: {len(spelled)}")
    for word in args.literal:
        quoted = re.compile("[\"']" + re.escape(word) + "[\"']")
        spelled = [p for p in production_files(repo, SPELL_FOLDERS, SPELL_SUFFIXES) if quoted.search(p.read_text())]
        print(f"files with the literal {word!r}: {len(spelled)}")


if __name__ == "__main__":
    main()
