#!/usr/bin/env python3
"""Every example config against the config's JSON Schema, with a real validator (CTest
Schema.ExampleConfigsValidate).

  validate_configs.py SOURCE_DIR

Checks that configs/schema/cell.schema.json is a valid draft 2020-12 schema and that every
configs/*.json validates against it; exit 1 with one line per error, 77 (skipped) where the
Python package jsonschema (Debian: python3-jsonschema, scripts/setup.sh) is missing.
"""
import glob
import json
import os
import sys

try:
    import jsonschema
except ImportError:
    print("validate_configs: python3-jsonschema is not installed: skipped")
    sys.exit(77)


def main(source):
    with open(os.path.join(source, "configs", "schema", "cell.schema.json")) as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    paths = sorted(glob.glob(os.path.join(source, "configs", "*.json")))
    errors = 0
    for path in paths:
        with open(path) as f:
            config = json.load(f)
        for e in validator.iter_errors(config):
            pointer = "/" + "/".join(str(p) for p in e.absolute_path)
            print(f"{path}: {pointer}: {e.message}")
            errors += 1
    print(f"validate_configs: {len(paths)} configs, {errors} errors")
    return 1 if errors or len(paths) < 3 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
