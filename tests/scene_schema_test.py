#!/usr/bin/env python3
"""Keeps docs/scene.schema.json in agreement with durer's JSON reader.

The schema must itself be a valid JSON Schema (draft 2020-12); every JSON scene that durer
reads and ships (assets/scenes, tests/data) must pass it; and every scene of
tests/data/invalid_scenes, which durer's reader refuses (tests/validate_test.cpp checks that),
must fail it, with an error that names the key its row of expected.tsv gives.

It needs python3-jsonschema (scripts/setup installs it). Without it the test fails: a
skipped check would pass unnoticed.
"""
import json
import pathlib
import sys

SOURCE = pathlib.Path(__file__).resolve().parent.parent
SCHEMA = SOURCE / "docs" / "scene.schema.json"
INVALID = SOURCE / "tests" / "data" / "invalid_scenes"
# JSON files under tests/data that are no scenes.
NOT_SCENES = {SOURCE / "tests" / "data" / "docs" / "batch.json"}


def good_scenes():
    scenes = sorted((SOURCE / "assets" / "scenes").glob("*.json"))
    for path in sorted((SOURCE / "tests" / "data").rglob("*.json")):
        if INVALID in path.parents or path in NOT_SCENES:
            continue
        scenes.append(path)
    return scenes


def invalid_scenes():
    rows = []
    for line in (INVALID / "expected.tsv").read_text(encoding="utf-8").splitlines():
        if not line or line.startswith("#"):
            continue
        name, _durer_says, key = line.split("\t")
        rows.append((INVALID / name, key))
    return rows


def every_error(errors):
    """The errors and, for anyOf/oneOf/if, the errors of their branches."""
    for error in errors:
        yield error
        yield from every_error(error.context or [])


def names_key(error, key):
    """Whether the error is at the key (it is in the error's path), or names it (a missing,
    unexpected or forbidden key, which the message quotes)."""
    if key in [str(part) for part in error.absolute_path]:
        return True
    return error.validator in ("required", "dependentRequired", "additionalProperties", "not") and (
        "'" + key + "'" in error.message)


def main():
    try:
        import jsonschema
    except ImportError:
        print("FAIL: python3-jsonschema is not installed (scripts/setup installs it)")
        return 1
    failures = []
    schema = json.loads(SCHEMA.read_text(encoding="utf-8"))
    try:
        jsonschema.Draft202012Validator.check_schema(schema)
    except jsonschema.exceptions.SchemaError as e:
        print(f"FAIL: {SCHEMA.relative_to(SOURCE)} is not a valid draft 2020-12 schema: {e.message}")
        return 1
    validator = jsonschema.Draft202012Validator(schema)

    good = good_scenes()
    for path in good:
        errors = sorted(validator.iter_errors(json.loads(path.read_text(encoding="utf-8"))), key=lambda e: e.path)
        for error in errors:
            where = "/".join(str(p) for p in error.absolute_path)
            failures.append(f"{path.relative_to(SOURCE)}: valid for durer, but the schema says at /{where}: {error.message}")

    invalid = invalid_scenes()
    listed = {path for path, _ in invalid}
    for path in sorted(INVALID.glob("*.json")):
        if path not in listed:
            failures.append(f"{path.relative_to(SOURCE)}: not in expected.tsv")
    for path, key in invalid:
        errors = list(validator.iter_errors(json.loads(path.read_text(encoding="utf-8"))))
        if not errors:
            failures.append(f"{path.relative_to(SOURCE)}: durer refuses it, but the schema accepts it")
        elif not any(names_key(e, key) for e in every_error(errors)):
            said = "; ".join(e.message for e in errors)
            failures.append(f"{path.relative_to(SOURCE)}: the schema refuses it, but no error names '{key}': {said}")

    for failure in failures:
        print("FAIL:", failure)
    print(f"{len(good)} valid scenes pass the schema and {len(invalid)} invalid ones fail it"
          if not failures else f"{len(failures)} disagreement(s) between the schema and durer's reader")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
