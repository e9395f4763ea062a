#!/usr/bin/env python3
"""Validates graph files against schemas/graph.schema.json as an editor's YAML language server does
(JSON Schema draft-07, Debian's python3-jsonschema Draft7Validator).

usage: validate_graphs.py SCHEMA GRAPHS_DIR FIXTURES_DIR

- the schema itself must be a valid draft-07 schema declaring draft-07 and using no keyword of a
  later draft;
- every *.yaml under GRAPHS_DIR must validate and begin with the line
  `# yaml-language-server: $schema=<relative path to SCHEMA>`;
- every fixture FIXTURES_DIR/pass-*.yaml must validate, every fail-*.yaml must not.
Exit 0: all as expected; 1: a failure; 77: python3-jsonschema is missing (CTest: skipped).
"""
import json
import os
import sys

try:
    import jsonschema
except ImportError:
    print("SKIP: python3-jsonschema is not installed (apt-get install -y python3-jsonschema); "
          "the graphs were not validated against the schema")
    sys.exit(77)
import yaml

# Keywords draft-07 does not know (2019-09 and 2020-12): a draft-07 validator ignores them, so a
# schema using them checks less than it says.
LATER_KEYWORDS = {"$defs", "$anchor", "$dynamicRef", "$dynamicAnchor", "$recursiveRef",
                  "$recursiveAnchor", "$vocabulary", "unevaluatedProperties", "unevaluatedItems",
                  "dependentSchemas", "dependentRequired", "prefixItems", "minContains",
                  "maxContains"}
DRAFT07 = "http://json-schema.org/draft-07/schema#"


def later_keywords(node, path="#"):
    found = []
    if isinstance(node, dict):
        for k, v in node.items():
            # the names under properties/definitions are names, not keywords
            if k not in ("properties", "definitions", "patternProperties") and k in LATER_KEYWORDS:
                found.append(path + "/" + k)
            if k in ("properties", "definitions", "patternProperties") and isinstance(v, dict):
                for name, sub in v.items():
                    found += later_keywords(sub, path + "/" + k + "/" + name)
            else:
                found += later_keywords(v, path + "/" + k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            found += later_keywords(v, path + "/" + str(i))
    return found


def errors_of(validator, path):
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    return sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))


def describe(e):
    where = "/".join(str(p) for p in e.absolute_path) or "(top)"
    # anyOf/allOf failures say little; the deepest sub-error says what is wrong
    best = jsonschema.exceptions.best_match([e])
    return f"{where}: {best.message}"


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    schema_path, graphs_dir, fixtures_dir = (os.path.abspath(a) for a in sys.argv[1:])
    with open(schema_path, encoding="utf-8") as f:
        schema = json.load(f)
    failures = []
    if schema.get("$schema") != DRAFT07:
        failures.append(f"{schema_path}: $schema is {schema.get('$schema')!r}, not {DRAFT07!r}")
    for where in later_keywords(schema):
        failures.append(f"{schema_path}: {where}: not a draft-07 keyword")
    try:
        jsonschema.Draft7Validator.check_schema(schema)
    except jsonschema.exceptions.SchemaError as e:
        failures.append(f"{schema_path}: not a valid draft-07 schema: {e.message}")
        for f in failures:
            print("FAIL", f)
        return 1
    validator = jsonschema.Draft7Validator(schema)

    graphs = []
    for root, _dirs, files in os.walk(graphs_dir):
        graphs += [os.path.join(root, n) for n in files if n.endswith((".yaml", ".yml"))]
    graphs.sort()
    if not graphs:
        failures.append(f"{graphs_dir}: no graph files")
    for g in graphs:
        rel = os.path.relpath(g, graphs_dir)
        want = "# yaml-language-server: $schema=" + os.path.relpath(schema_path, os.path.dirname(g))
        with open(g, encoding="utf-8") as f:
            first = f.readline().rstrip("\n")
        if first != want:
            failures.append(f"graphs/{rel}:1: first line is {first!r}, expected {want!r}")
        errs = errors_of(validator, g)
        for e in errs:
            failures.append(f"graphs/{rel}: {describe(e)}")
        print(("ok   " if not errs else "FAIL ") + "graphs/" + rel)

    fixtures = sorted(n for n in os.listdir(fixtures_dir) if n.endswith(".yaml"))
    if not any(n.startswith("pass-") for n in fixtures) or not any(n.startswith("fail-") for n in fixtures):
        failures.append(f"{fixtures_dir}: expected pass-*.yaml and fail-*.yaml fixtures")
    for n in fixtures:
        errs = errors_of(validator, os.path.join(fixtures_dir, n))
        if n.startswith("pass-"):
            for e in errs:
                failures.append(f"fixture {n} should pass: {describe(e)}")
            print(("ok   " if not errs else "FAIL ") + n + " (must pass)")
        elif n.startswith("fail-"):
            if not errs:
                failures.append(f"fixture {n} should fail validation but passed")
            print(("ok   " if errs else "FAIL ") + n + " (must fail)" +
                  (": " + describe(errs[0]) if errs else ""))

    for f in failures:
        print("FAIL", f)
    print(f"{len(graphs)} graphs, {len(fixtures)} fixtures, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
