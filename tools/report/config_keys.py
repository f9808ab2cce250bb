#!/usr/bin/env python3
"""Markdown table of every run-config key, from the settings registry itself.

    tools/report/config_keys.py [RBSIM_EXE]

Runs `rbsim run --list-keys` (columns: key, type, default, range, meaning, separated by
two or more spaces) and prints `| key | type | default | values | meaning |` rows: the
config reference of docs/usage/run.md is this output, so it cannot drift from the code
(test_run_cli checks every key's row is in docs/usage/run.md, an `arch.*` key's in
docs/usage/arch.md). The `arch.*` keys are left out: docs/usage/arch.md's key table is
`rbsim rays --list-arch-keys`, from the same table.
"""
import re
import subprocess
import sys


def rows(exe):
    out = subprocess.run([exe, "run", "--list-keys"], check=True, capture_output=True,
                         text=True).stdout
    for line in out.splitlines():
        if line.strip():
            yield re.split(r"\s{2,}", line.strip(), maxsplit=4)


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "build/release/rbsim"
    print("| key | type | default | values | meaning |")
    print("|---|---|---|---|---|")
    for key, typ, default, values, meaning in rows(exe):
        if key.startswith("arch."):
            continue
        values = values.replace("|", "\\|")
        print(f"| `{key}` | {typ} | `{default}` | {values} | {meaning} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
