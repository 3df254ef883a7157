#!/usr/bin/env python3
"""House rules of issue 17: no file in core/, ui/ or app/ over 600 lines, no function over 80.

A function's length is counted from the line of its name to the line of its closing brace. The
scanner strips comments, strings and character literals, then follows the braces: a block opened
after a parenthesised signature at namespace or class level is a function; namespace, class,
struct, union, enum and extern blocks are walked into. Lambdas and local classes count as part of
the function that holds them.

Usage: house_rules.py [ROOT] [--max-file N] [--max-function N] [--list N]
Exit status 1 when a rule is broken (each offender is printed), 0 otherwise.
"""
import argparse
import os
import re
import sys

SOURCE_DIRS = ("core", "ui", "app")
EXTENSIONS = (".h", ".hpp", ".cpp", ".cc")


def strip_code(text):
    """Blank comments, string and char literals (keeping newlines, so line numbers hold)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        nxt = text[i + 1] if i + 1 < n else ""
        if c == "/" and nxt == "/":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c == "/" and nxt == "*":
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and nxt == '"':
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if m:
                close = ")" + m.group(1) + '"'
                j = text.find(close, i + m.end())
                j = n if j < 0 else j + len(close)
                out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:j]))
                i = j
            else:
                out.append(c)
                i += 1
        elif c in "\"'":
            # A digit separator (1'000) is not a char literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and nxt.isalnum():
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(c + " " * max(0, j - i - 2) + c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


TRANSPARENT = re.compile(r"\b(namespace|class|struct|union|enum|extern)\b")
NOT_FUNCTION = re.compile(r"(=\s*$|\b(return|if|for|while|switch|do|else)\b)")


def functions(text):
    """Yield (name, first_line, last_line) for each function body in stripped code."""
    # Remove preprocessor lines (they may hold unbalanced parentheses in macros).
    text = re.sub(r"(?m)^[ \t]*#.*(\\\n.*)*$", lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)
    stack = []  # each entry: "scope" (walked into) or "function" / "other"
    head_start = 0
    func_open = None
    for pos, c in enumerate(text):
        if c == "{":
            inside_function = any(s == "function" for s in stack)
            head = text[head_start:pos]
            if inside_function:
                stack.append("other")
            elif re.search(r"\)[\w\s]*:(?!:)", head) and re.search(r"[\w>]\s*$", head):
                stack.append("init")  # m_b{a} in a constructor's initialiser list: still the head
                continue
            else:
                flat = " ".join(head.split())
                if TRANSPARENT.search(flat) and "(" not in flat.split("{")[0].split(":")[0]:
                    stack.append("scope")
                elif "(" in flat and not NOT_FUNCTION.search(flat) and not flat.rstrip().endswith("="):
                    m = re.search(r"([~\w:<>]+)\s*\(", flat)
                    name = m.group(1) if m else flat[:40]
                    first = head_start + (len(head) - len(head.lstrip()))
                    stack.append("function")
                    func_open = (name, text.count("\n", 0, first) + 1)
                else:
                    stack.append("other")
            head_start = pos + 1
        elif c == "}":
            kind = stack.pop() if stack else "scope"
            if kind == "init":
                continue
            if kind == "function" and not any(s == "function" for s in stack):
                yield func_open[0], func_open[1], text.count("\n", 0, pos) + 1
            head_start = pos + 1
        elif c == ";":
            if not any(s == "function" for s in stack):
                head_start = pos + 1
        elif c == ":" and not any(s == "function" for s in stack):
            # "public:" / "private:" labels end a head; "::" and initializer lists do not.
            before = text[head_start:pos].strip()
            if before in ("public", "private", "protected", "signals", "public slots",
                          "private slots", "protected slots", "Q_SIGNALS", "Q_SLOTS"):
                head_start = pos + 1


def self_test():
    """The scanner on code with known answers: a 81-line function is seen, braces inside strings,
    comments, lambdas and initialiser lists do not confuse it, class and namespace blocks are walked into."""
    body = "\n".join(f"    x += {i};" for i in range(78))
    code = ("namespace a { namespace {\n"
            "struct S { int f() const { return 1; }\n  public:\n  void g(); };\n"
            "}  // namespace\n"
            "int longOne(int x) {\n" + body + "\n    return x;\n}\n"
            "void S::g() {\n  auto l = [](int v) { return v; };\n  const char* s = \"}{\";  // }\n"
            "  int v[] = {1, 2};\n}\n"
            "Widget::Widget(int a) : m_a(a), m_b{a} {\n  /* { */\n}\n}\n")
    found = {name: last - first + 1 for name, first, last in functions(strip_code(code))}
    expected = {"f": 1, "longOne": 81, "S::g": 5, "Widget::Widget": 3}
    if found != expected:
        print(f"house rules self-test failed: found {found}, expected {expected}")
        return 1
    print("house rules self-test: ok")
    return 0


def main():
    if "--self-test" in sys.argv:
        return self_test()
    parser = argparse.ArgumentParser()
    parser.add_argument("root", nargs="?", default=os.path.join(os.path.dirname(__file__), ".."))
    parser.add_argument("--max-file", type=int, default=600)
    parser.add_argument("--max-function", type=int, default=80)
    parser.add_argument("--list", type=int, default=0, help="print the N longest functions")
    args = parser.parse_args()

    missing = [d for d in SOURCE_DIRS if not os.path.isdir(os.path.join(args.root, d))]
    if missing:
        print(f"house rules: {args.root}: no {', '.join(missing)} folder (not the repository's root?)")
        return 2
    broken = 0
    longest = []
    for top in SOURCE_DIRS:
        for dirpath, _, names in os.walk(os.path.join(args.root, top)):
            for name in sorted(names):
                if not name.endswith(EXTENSIONS):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, args.root)
                with open(path, encoding="utf-8", errors="replace") as f:
                    text = f.read()
                lines = text.count("\n") + (0 if text.endswith("\n") else 1)
                if lines > args.max_file:
                    print(f"{rel}: {lines} lines (over {args.max_file})")
                    broken += 1
                for func, first, last in functions(strip_code(text)):
                    length = last - first + 1
                    longest.append((length, f"{rel}:{first}", func))
                    if length > args.max_function:
                        print(f"{rel}:{first}: {func} has {length} lines (over {args.max_function})")
                        broken += 1
    if args.list:
        for length, where, func in sorted(longest, reverse=True)[: args.list]:
            print(f"{length:5d}  {where}  {func}")
    print(f"house rules: {len(longest)} functions scanned, {broken} over the limits")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
