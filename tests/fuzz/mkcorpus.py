#!/usr/bin/env python3
"""mkcorpus.py -- (re)build the committed seed corpora tests/fuzz/corpus/<target>/ from the
project's own valid files and the bad-input cases written inline in the tests.

Run from the repo root: python3 tests/fuzz/mkcorpus.py. Files named regress-* (inputs of
fixed findings) are never touched. Seeds are named by content hash, so re-running is
idempotent.
"""
import ast
import glob
import hashlib
import os
import re

OUT = "tests/fuzz/corpus"
LIT = re.compile(r'"(?:[^"\\\n]|\\.)*"')


def c_string_groups(src):
    """Adjacent C string literals joined, as the compiler joins them."""
    groups, cur, last_end = [], [], None
    for m in LIT.finditer(src):
        if cur and src[last_end:m.start()].strip() == "":
            cur.append(m.group(0))
        else:
            if cur:
                groups.append(cur)
            cur = [m.group(0)]
        last_end = m.end()
    if cur:
        groups.append(cur)
    out = []
    for g in groups:
        try:
            out.append("".join(ast.literal_eval(s) for s in g))
        except (ValueError, SyntaxError):
            pass
    return out


def put(target, data):
    if isinstance(data, str):
        data = data.encode()
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    name = "seed-" + hashlib.sha1(data).hexdigest()[:16]
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def main():
    cfg_src = open("tests/test_config.c").read()
    strings = c_string_groups(cfg_src)
    base = next(s for s in strings if s.startswith("; test wing\n[planform]\n"))
    for path in ["tables/default.ini", "tests/fuzz/tiny.ini"]:
        put("config", open(path).read())
    for s in strings:
        if "\n" in s and ("[" in s or "=" in s):
            put("config", s)
            put("config", base + s)  # the tests' plus(BASE, ...) cases
    # axes: every [grid] value in the valid files and every axis string of test_config
    for m in re.finditer(r'saw_config_parse_axis\(&\w+, ("(?:[^"\\]|\\.)*")', cfg_src):
        put("axis", ast.literal_eval(m.group(1)))
    for path in ["tables/default.ini", "tests/fuzz/tiny.ini"]:
        for m in re.finditer(r"^\w+_(?:deg|m_s)\s*=\s*([^;\n]+)", open(path).read(), re.M):
            put("axis", m.group(1).strip())
    # scenarios
    put("scenario", open("tables/paper.ini").read())
    scn = c_string_groups(open("tests/test_scenario.c").read())
    sbase = next(s for s in scn if s.startswith("[speed]\ninitial_m_s = 30"))
    for s in scn:
        if "\n" in s and ("[" in s or "=" in s):
            put("scenario", s)
            put("scenario", sbase + s)
    # Selig files: the tests' data, good and bad
    for path in glob.glob("tests/data/airfoils/*.dat"):
        put("airfoil", open(path, "rb").read())


if __name__ == "__main__":
    main()
