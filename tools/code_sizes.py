#!/usr/bin/python3
"""Size rules of the product code (controller/, robot/, harness/), counted by clang.

    tools/code_sizes.py BUILD_DIR [--report]

Rules: no source file over 800 lines; no function over 100 lines (a lambda counts as part of the
function that holds it); no class or struct with more than 20 public members (data members and
methods, constructors and operators left out). Exempt, as declarative tables: field lists
(functions named `visit`, and the records whose fields such a list names, e.g. a parameter
section), and the tables listed in TABLES below, each with its reason. The translation units come
from BUILD_DIR/compile_commands.json (CMake writes it), parsed with libclang (Debian
python3-clang-14) with each unit's own flags. Exit 1 when a rule is broken, naming each case;
--report also lists the ten largest files and functions.
"""

import json
import os
import re
import shlex
import sys
from concurrent.futures import ProcessPoolExecutor

import clang.cindex as ci

MAX_FILE_LINES = 800
MAX_FUNCTION_LINES = 100
MAX_PUBLIC_MEMBERS = 20
PRODUCT_DIRS = ("controller", "robot", "harness")
SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc")

# Declarative tables: long by nature, one entry per row (file relative to the root, function).
TABLES = {
    ("robot/trace/src/trace_schema.cpp", "build"): "the trace schema, one entry per column",
}

FUNCTION_KINDS = {
    ci.CursorKind.FUNCTION_DECL,
    ci.CursorKind.CXX_METHOD,
    ci.CursorKind.CONSTRUCTOR,
    ci.CursorKind.DESTRUCTOR,
    ci.CursorKind.FUNCTION_TEMPLATE,
    ci.CursorKind.CONVERSION_FUNCTION,
}
RECORD_KINDS = {ci.CursorKind.CLASS_DECL, ci.CursorKind.STRUCT_DECL, ci.CursorKind.CLASS_TEMPLATE}
MEMBER_KINDS = {
    ci.CursorKind.FIELD_DECL,
    ci.CursorKind.CXX_METHOD,
    ci.CursorKind.FUNCTION_TEMPLATE,
    ci.CursorKind.VAR_DECL,  # static data members
}


def product_file(root, path):
    rel = os.path.relpath(os.path.realpath(path), root)
    if rel.startswith("..") or not rel.endswith(SOURCE_SUFFIXES):
        return None
    return rel if rel.split(os.sep, 1)[0] in PRODUCT_DIRS else None


def public_members(cursor):
    default_public = cursor.kind == ci.CursorKind.STRUCT_DECL
    public = default_public
    count = 0
    for child in cursor.get_children():
        if child.kind == ci.CursorKind.CXX_ACCESS_SPEC_DECL:
            public = child.access_specifier == ci.AccessSpecifier.PUBLIC
            continue
        if not public or child.kind not in MEMBER_KINDS:
            continue
        if child.spelling.startswith("operator"):
            continue
        count += 1
    return count


def scan_unit(args):
    root, entry = args
    index = ci.Index.create()
    flags = [a for a in entry["arguments"][1:] if a not in ("-c", "-o") and not a.endswith(".o")]
    flags = [f for f in flags if f != entry["file"]]
    # GCC-only options that libclang does not know are harmless warnings; parse as C++17.
    unit = index.parse(entry["file"], args=flags + ["-Wno-unknown-warning-option"], options=0)
    functions, records, listed = [], [], set()

    def walk(cursor, owner):
        for child in cursor.get_children():
            loc = child.location
            rel = product_file(root, loc.file.name) if loc.file else None
            if child.kind in (ci.CursorKind.NAMESPACE, ci.CursorKind.LINKAGE_SPEC):
                walk(child, owner)
                continue
            if rel is None:
                continue
            if child.kind in FUNCTION_KINDS and child.spelling == "visit":
                # A field list: the records its parameters name are declarative.
                for param in child.get_children():
                    if param.kind == ci.CursorKind.PARM_DECL:
                        listed.update(re.findall(r"[A-Za-z_]\w*", param.type.spelling))
            if child.kind in FUNCTION_KINDS and child.is_definition():
                lines = child.extent.end.line - child.extent.start.line + 1
                name = child.spelling
                parent = child.semantic_parent
                qualified = name
                if parent is not None and parent.kind in RECORD_KINDS:
                    qualified = parent.spelling + "::" + name
                functions.append((rel, child.extent.start.line, qualified, name, lines))
            elif child.kind in RECORD_KINDS and child.is_definition():
                records.append((rel, child.extent.start.line, child.spelling,
                                public_members(child)))
                walk(child, child)

    walk(unit.cursor, None)
    return functions, records, listed


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    build = sys.argv[1]
    report = "--report" in sys.argv[2:]
    root = os.path.realpath(os.path.join(os.path.dirname(__file__), ".."))
    commands_path = os.path.join(build, "compile_commands.json")
    try:
        with open(commands_path) as f:
            commands = json.load(f)
    except OSError as e:
        print(f"error: {commands_path}: {e.strerror} (configure the build with CMake first)",
              file=sys.stderr)
        return 2
    units = []
    for entry in commands:
        if "arguments" not in entry:
            entry["arguments"] = shlex.split(entry["command"])
        if product_file(root, entry["file"]):
            units.append((root, entry))
    with ProcessPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        results = list(pool.map(scan_unit, units))

    functions, records, listed = {}, {}, set()
    for fs, rs, ls in results:
        listed.update(ls)
        for rel, line, qualified, name, lines in fs:
            functions[(rel, line)] = (qualified, name, lines)
        for rel, line, name, count in rs:
            records[(rel, line)] = (name, count)

    files = {}
    for dirpath, _, names in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        if rel_dir.split(os.sep, 1)[0] not in PRODUCT_DIRS:
            continue
        for n in names:
            if n.endswith(SOURCE_SUFFIXES):
                path = os.path.join(dirpath, n)
                with open(path, errors="replace") as f:
                    files[os.path.relpath(path, root)] = sum(1 for _ in f)

    broken = []
    for rel, lines in sorted(files.items()):
        if lines > MAX_FILE_LINES:
            broken.append(f"{rel}: {lines} lines (at most {MAX_FILE_LINES})")
    for (rel, line), (qualified, name, lines) in sorted(functions.items()):
        if lines <= MAX_FUNCTION_LINES or name == "visit" or (rel, name) in TABLES:
            continue
        broken.append(f"{rel}:{line}: {qualified}: {lines} lines (at most {MAX_FUNCTION_LINES})")
    for (rel, line), (name, count) in sorted(records.items()):
        if count > MAX_PUBLIC_MEMBERS and name not in listed:
            broken.append(f"{rel}:{line}: {name}: {count} public members (at most "
                          f"{MAX_PUBLIC_MEMBERS})")

    print(f"{len(files)} product files, {len(functions)} function definitions, "
          f"{len(records)} classes and structs counted in {len(units)} translation units")
    if report:
        print("largest files:")
        for rel, lines in sorted(files.items(), key=lambda kv: -kv[1])[:10]:
            print(f"  {lines:5d}  {rel}")
        print("longest functions:")
        for (rel, line), (qualified, _, lines) in sorted(functions.items(),
                                                         key=lambda kv: -kv[1][2])[:10]:
            print(f"  {lines:5d}  {rel}:{line} {qualified}")
        print("most public members:")
        for (rel, line), (name, count) in sorted(records.items(), key=lambda kv: -kv[1][1])[:10]:
            print(f"  {count:5d}  {rel}:{line} {name}")
    for b in broken:
        print("too large: " + b)
    if broken:
        print(f"{len(broken)} size rules broken")
        return 1
    print("every size rule holds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
