#!/usr/bin/python3
"""Validates JSON files against a JSON Schema (draft 2020-12) with Debian's python3-jsonschema.

Usage: /usr/bin/python3 scripts/validate_json.py SCHEMA FILE [FILE ...]
Exit 0 when every file is valid; 1 with one line per error (file, JSON path, message).
It is an independent check of what sfsreport writes: the validator is not ours.
"""
import json
import sys

import jsonschema


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        schema = json.load(f)
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    validator = cls(schema)
    bad = 0
    for path in argv[2:]:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        errors = sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))
        for e in errors:
            where = "/".join(str(p) for p in e.absolute_path) or "(root)"
            print(f"{path}: {where}: {e.message}", file=sys.stderr)
        bad += bool(errors)
        if not errors:
            print(f"{path}: valid ({schema.get('title', argv[1])})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
