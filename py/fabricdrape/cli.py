"""Command line of fabricdrape: ``python -m fabricdrape ...`` (also the ``fabricdrape`` script).

    fabric list                      the library's fabrics
    fabric show NAME|PATH [--json]   inputs and derived quantities of a fabric
    fabric schema                    the keys and units of fabric files
    doctor                           checks every native dependency for real

Errors print one line ``fabricdrape: error: ...`` (more lines for several problems) and
exit with status 2; nothing is written.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from . import fabric_schema, fabrics
from .errors import InvalidInputError, SimulationError


def _fmt(x: float | None, unit: str = "") -> str:
    if x is None:
        return "-"
    return f"{x:.4g} {unit}".rstrip()


def _show(args: argparse.Namespace) -> int:
    fab = fabrics.get(args.fabric)
    s = fab.summary()
    if args.json:
        print(json.dumps(s, indent=2))
        return 0
    print(f"fabric {s['name']}" + (f"  [{s['source']}]" if s["source"] else ""))
    rows = [
        ("rho", "areal density", s["rho"], "kg/m^2"),
        ("D1", "tensile modulus, warp", s["D1"], "N/m"),
        ("D2", "tensile modulus, weft", s["D2"], "N/m"),
        ("Ds", "shear modulus", s["Ds"], "N/m"),
        ("nu1", "Poisson ratio, warp load", s["nu1"], ""),
        ("nu2", "Poisson ratio, weft load", s["nu2"], ""),
        ("H1", "bending modulus, warp", s["H1"], "N*m"),
        ("H2", "bending modulus, weft", s["H2"], "N*m"),
        ("Hs", "twisting modulus", s["Hs"], "N*m"),
        ("mu1", "bending Poisson ratio, warp", s["mu1"], ""),
        ("mu2", "bending Poisson ratio, weft", s["mu2"], ""),
        ("thickness_m", "thickness", s["thickness_m"], "m"),
        ("friction", "friction coefficient", s["friction"], ""),
        ("D45", "tensile modulus at 45 deg", s["D45"], "N/m"),
        ("H45", "bending modulus at 45 deg", s["H45"], "N*m"),
        ("bending_length_1_m", "bending length, warp", s["bending_length_1_m"], "m"),
        ("bending_length_2_m", "bending length, weft", s["bending_length_2_m"], "m"),
        ("reciprocity_mismatch", "|nu1 D2 - nu2 D1| / max", s["reciprocity_mismatch"], ""),
    ]
    for key, label, value, unit in rows:
        print(f"  {key:22s} {_fmt(value, unit):>16s}   {label}")
    for w in s["warnings"]:
        print(f"  warning: {w}")
    return 0


def _list(args: argparse.Namespace) -> int:
    for name in fabrics.names():
        print(f"{name:14s} {fabrics.describe(name)}")
    return 0


def _schema(args: argparse.Namespace) -> int:
    print(fabric_schema.describe())
    return 0


def _doctor(args: argparse.Namespace) -> int:
    from . import doctor

    ok = True
    for check in doctor.run_all():
        ok &= check.ok
        print(f"{'ok  ' if check.ok else 'FAIL'} {check.name:10s} {check.detail}")
    return 0 if ok else 1


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="fabricdrape", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    fab = sub.add_parser("fabric", help="the fabric library and fabric files")
    fsub = fab.add_subparsers(dest="fabric_command", required=True)
    show = fsub.add_parser("show", help="inputs and derived quantities of a fabric")
    show.add_argument("fabric", help="library name (see 'fabric list') or a .toml/.json path")
    show.add_argument("--json", action="store_true", help="print JSON (SI units)")
    show.set_defaults(func=_show)
    fsub.add_parser("list", help="the library's fabrics").set_defaults(func=_list)
    fsub.add_parser("schema", help="keys and units of fabric files").set_defaults(func=_schema)
    sub.add_parser("doctor", help="check every native dependency").set_defaults(func=_doctor)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (InvalidInputError, SimulationError) as e:
        print(f"fabricdrape: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
