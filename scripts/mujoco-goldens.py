#!/usr/bin/env python3
"""Regenerate the MuJoCo golden tables of tests/mjcf_baxter.rs and tests/mjcf_menagerie.rs.

The tables live in ONE generated module, tests/support/mujoco_goldens.rs; this script is its only author.
MuJoCo 4.0.1's compiler (Python bindings, `mujoco.MjModel.from_xml_string`) compiles each MJCF file with its
mesh geoms (every <geom mesh=...>) and its mesh assets (<asset><mesh>) removed: MuJoCo needs the mesh files,
which the tests do not have, and every body carrying mesh geoms has an explicit <inertial>, so removing them
changes no mass property. Nothing else is changed. Files:

  baxter     assets/baxter/baxter.xml
  menagerie  ../shared/assets/menagerie/<model>/<file>.xml (seven arms; panda and xarm7 with their tendons and
             equality constraints, which MuJoCo compiles and which do not change the tables)

Tables (MuJoCo's numbers, Python's shortest round-trip repr, -0.0 written 0.0):
  baxter::BODIES      body name, body_pos, body_quat, body_mass, body_ipos, body_iquat, body_inertia
  baxter::JOINTS      jnt name, jnt_pos, jnt_axis, jnt_range
  baxter::GEOMS       non-mesh geoms in order: geom_bodyid, geom_size, geom_pos, geom_quat
  baxter::DOF_PARENT  dof_parentid
  menagerie::NAME            bodies as baxter::BODIES
  menagerie::NAME_JOINTS     jnt name, jnt_range if jnt_limited else None, dof_armature, dof_damping
  menagerie::NAME_GEOMS      as baxter::GEOMS
  menagerie::NAME_SITES      site_bodyid, [0, 0, 0], site_pos, site_quat

Usage (from the repository root; .venv from scripts/install-mujoco.sh):

  .venv/bin/python scripts/mujoco-goldens.py            # print the module to stdout
  .venv/bin/python scripts/mujoco-goldens.py --write    # rewrite tests/support/mujoco_goldens.rs
  .venv/bin/python scripts/mujoco-goldens.py --check    # compare with the committed tables; exit 1 on a mismatch
  .venv/bin/python scripts/mujoco-goldens.py --check --against tests/mjcf_baxter.rs ...   # other files

--check regenerates every table and compares it, token by token (layout, commas and comments ignored), with the
`const NAME` of the same name found in the --against files (default: the generated module): names, indices and
None/Some must be identical, numbers equal to 1e-15 relative (they are printed to round-trip, so the check
normally reports every number identical). It lists each table as "identical", "equal within 1e-15" or the first
differing rows, and fails when a table is missing or differs.
"""

import argparse
import math
import pathlib
import re
import sys
import xml.etree.ElementTree as ET

ROOT = pathlib.Path(__file__).resolve().parent.parent
MODULE = ROOT / "tests/support/mujoco_goldens.rs"
BAXTER = ROOT / "assets/baxter/baxter.xml"
MENAGERIE = ROOT.parent / "shared/assets/menagerie"
# Table prefix, path under MENAGERIE; in the tests' order.
MENAGERIE_FILES = [
    ("UR5E", "universal_robots_ur5e/ur5e.xml"),
    ("IIWA14", "kuka_iiwa_14/iiwa14.xml"),
    ("SAWYER", "rethink_robotics_sawyer/sawyer.xml"),
    ("GEN3", "kinova_gen3/gen3.xml"),
    ("BAXTER", "rethink_robotics_baxter/baxter.xml"),
    ("PANDA", "franka_emika_panda/panda.xml"),
    ("XARM7", "ufactory_xarm7/xarm7.xml"),
]
RELATIVE_TOLERANCE = 1e-15


def without_meshes(path):
    """The MJCF text with every <geom mesh=...> and every <asset><mesh> removed."""
    tree = ET.parse(path)
    root = tree.getroot()
    for parent in root.iter():
        for child in list(parent):
            is_mesh_geom = child.tag == "geom" and "mesh" in child.attrib
            is_mesh_asset = child.tag == "mesh" and parent.tag == "asset"
            if is_mesh_geom or is_mesh_asset:
                parent.remove(child)
    if any(e.tag == "include" for e in root.iter()):
        sys.exit(f"{path}: <include> is not handled by this script")
    return ET.tostring(root, encoding="unicode")


def compile_model(path):
    import mujoco  # noqa: PLC0415 (only the generating modes need MuJoCo)

    if mujoco.__version__ != "4.0.1":
        sys.exit(f"MuJoCo {mujoco.__version__} found; the goldens are MuJoCo 4.0.1's")
    xml = without_meshes(path)
    return mujoco, mujoco.MjModel.from_xml_string(xml)


def num(x):
    x = float(x) + 0.0  # -0.0 → 0.0
    if not math.isfinite(x):
        sys.exit(f"non-finite number {x}")
    return repr(x)


def arr(xs):
    return "[" + ", ".join(num(x) for x in xs) + "]"


def name(mujoco, m, kind, i):
    n = mujoco.mj_id2name(m, kind, i)
    if n is None:
        sys.exit(f"unnamed {kind} {i}: the tables are keyed by name")
    return '"' + n + '"'


def body_rows(mujoco, m):
    return [
        f"({name(mujoco, m, mujoco.mjtObj.mjOBJ_BODY, b)}, {arr(m.body_pos[b])}, {arr(m.body_quat[b])}, "
        f"{num(m.body_mass[b])}, {arr(m.body_ipos[b])}, {arr(m.body_iquat[b])}, {arr(m.body_inertia[b])})"
        for b in range(m.nbody)
    ]


def geom_rows(mujoco, m):
    return [
        f"({int(m.geom_bodyid[g])}, {arr(m.geom_size[g])}, {arr(m.geom_pos[g])}, {arr(m.geom_quat[g])})"
        for g in range(m.ngeom)
        if int(m.geom_type[g]) != int(mujoco.mjtGeom.mjGEOM_MESH)
    ]


def site_rows(m):
    return [
        f"({int(m.site_bodyid[s])}, [0.0, 0.0, 0.0], {arr(m.site_pos[s])}, {arr(m.site_quat[s])})"
        for s in range(m.nsite)
    ]


def check_hinge_or_slide(mujoco, m, what):
    for j in range(m.njnt):
        if int(m.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            sys.exit(f"{what}: joint {j} is not a hinge or slide (one dof per joint assumed)")


def table(const, ty, rows):
    body = "".join(f"    {r},\n" for r in rows)
    return f"pub const {const}: &[{ty}] = &[\n{body}];\n"


def generate():
    """The module's text and a dict table name → rows (for --check)."""
    tables = {}
    out = [
        "//! MuJoCo 4.0.1's compiled numbers for the MJCF files the loader tests read (`tests/mjcf_baxter.rs`,\n",
        "//! `tests/mjcf_menagerie.rs`): the reference those tests compare the loader against, not its output.\n",
        "//! GENERATED by `scripts/mujoco-goldens.py` (see its header for what each table holds); do not edit:\n",
        "//! `.venv/bin/python scripts/mujoco-goldens.py --write` regenerates it, `--check` compares.\n",
        "// The tables hold the files' literal ranges (1.5708, 3.1415, 6.28319 rad), not approximations of PI etc.\n",
        "#![allow(dead_code, clippy::approx_constant)]\n",
        "\n",
        "/// name, pos, quat, mass, ipos, iquat, inertia.\n",
        "pub type BodyRow = (&'static str, [f64; 3], [f64; 4], f64, [f64; 3], [f64; 4], [f64; 3]);\n",
        "/// body, size (zeros for sites), pos, quat.\n",
        "pub type FrameRow = (usize, [f64; 3], [f64; 3], [f64; 4]);\n",
        "\n",
    ]

    mujoco, m = compile_model(BAXTER)
    check_hinge_or_slide(mujoco, m, BAXTER)
    bodies = body_rows(mujoco, m)
    joints = [
        f"({name(mujoco, m, mujoco.mjtObj.mjOBJ_JOINT, j)}, {arr(m.jnt_pos[j])}, {arr(m.jnt_axis[j])}, "
        f"{arr(m.jnt_range[j])})"
        for j in range(m.njnt)
    ]
    geoms = geom_rows(mujoco, m)
    parents = [int(p) for p in m.dof_parentid]
    tables.update(BODIES=bodies, JOINTS=joints, GEOMS=geoms, DOF_PARENT=[str(p) for p in parents])
    out += [
        "/// `assets/baxter/baxter.xml`.\n",
        "pub mod baxter {\n",
        "    use super::{BodyRow, FrameRow};\n",
        "\n",
        "    /// name, pos, axis, range.\n",
        "    pub type JointRow = (&'static str, [f64; 3], [f64; 3], [f64; 2]);\n",
        "\n",
    ]
    out += ["    " + line + "\n" if line else "\n" for line in table("BODIES", "BodyRow", bodies).splitlines()]
    out += ["    " + line + "\n" for line in table("JOINTS", "JointRow", joints).splitlines()]
    out += ["    /// The non-mesh geoms, in order.\n"]
    out += ["    " + line + "\n" for line in table("GEOMS", "FrameRow", geoms).splitlines()]
    out += [
        "    /// `dof_parentid` (-1: none).\n",
        f"    pub const DOF_PARENT: [i32; {len(parents)}] = [{', '.join(str(p) for p in parents)}];\n",
        "}\n",
        "\n",
        "/// `../shared/assets/menagerie/*/*.xml`.\n",
        "pub mod menagerie {\n",
        "    use super::{BodyRow, FrameRow};\n",
        "\n",
        "    /// name, range (None: not limited), armature, damping.\n",
        "    pub type JointRow = (&'static str, Option<[f64; 2]>, f64, f64);\n",
    ]
    for prefix, rel in MENAGERIE_FILES:
        mujoco, m = compile_model(MENAGERIE / rel)
        check_hinge_or_slide(mujoco, m, rel)
        joints = []
        for j in range(m.njnt):
            rng = f"Some({arr(m.jnt_range[j])})" if m.jnt_limited[j] else "None"
            d = m.jnt_dofadr[j]
            joints.append(
                f"({name(mujoco, m, mujoco.mjtObj.mjOBJ_JOINT, j)}, {rng}, {num(m.dof_armature[d])}, "
                f"{num(m.dof_damping[d])})"
            )
        parts = [
            (prefix, "BodyRow", body_rows(mujoco, m)),
            (prefix + "_JOINTS", "JointRow", joints),
            (prefix + "_GEOMS", "FrameRow", geom_rows(mujoco, m)),
            (prefix + "_SITES", "FrameRow", site_rows(m)),
        ]
        out += ["\n", f"    // {rel}\n"]
        for const, ty, rows in parts:
            tables[const] = rows
            out += ["    " + line + "\n" for line in table(const, ty, rows).splitlines()]
    out += ["}\n"]
    return "".join(out), tables


# --check: compare token by token

TOKEN = re.compile(r'"[^"]*"|[-+]?(?:\d+\.\d*(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+|\d+)|[A-Za-z_]\w*|[\[\]()]')


def tokens(text):
    return TOKEN.findall(re.sub(r"//[^\n]*", "", text))


def shown(path):
    path = pathlib.Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def committed_tables(paths):
    """const NAME → list of row token lists, from every `const NAME: ... = &[...];` or `= [...];` in `paths`."""
    found = {}
    for path in paths:
        text = pathlib.Path(path).read_text()
        for mt in re.finditer(r"\bconst ([A-Z][A-Z0-9_]*)\s*:[^=]*=\s*&?\[", text):
            start, depth, i = mt.end(), 1, mt.end()
            while depth:
                depth += {"[": 1, "]": -1}.get(text[i], 0)
                i += 1
            found.setdefault(mt.group(1), (shown(path), split_rows(text[start : i - 1])))
    return found


def split_rows(inner):
    """Top-level rows of a table body: tuples "( ... )" or bare scalars."""
    rows, depth, cur = [], 0, []
    for t in tokens(inner):
        cur.append(t)
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(t, 0)
        if depth == 0:
            rows.append(cur)
            cur = []
    return rows


NUMBER = re.compile(r"[-+]?\d")
INTEGER = re.compile(r"[-+]?\d+$")


def same_token(a, b):
    """"identical", "close" (two floats within RELATIVE_TOLERANCE) or None."""
    if a == b:
        return "identical"
    if NUMBER.match(a) and NUMBER.match(b) and not INTEGER.match(a) and not INTEGER.match(b):
        x, y = float(a), float(b)
        if abs(x - y) <= RELATIVE_TOLERANCE * max(1.0, abs(x), abs(y)):
            return "close"
    return None


def check(tables, against):
    committed = committed_tables(against)
    failures, numbers, exact = 0, 0, 0
    for const, rows in tables.items():
        want = [tokens(r) for r in rows]
        if const not in committed:
            print(f"{const}: MISSING from {', '.join(map(shown, against))}")
            failures += 1
            continue
        path, have = committed[const]
        status, bad = "identical", []
        if len(have) != len(want):
            bad.append(f"  {len(want)} rows regenerated, {len(have)} committed")
        for i, (w, h) in enumerate(zip(want, have)):
            verdicts = [same_token(a, b) for a, b in zip(w, h)] if len(w) == len(h) else [None]
            if None in verdicts:
                bad.append(f"  row {i}: MuJoCo {' '.join(w)}\n  row {i}: {path} {' '.join(h)}")
                continue
            numbers += sum(1 for t in w if NUMBER.match(t))
            exact += sum(1 for t, v in zip(w, verdicts) if v == "identical" and NUMBER.match(t))
            if "close" in verdicts:
                status = f"equal within {RELATIVE_TOLERANCE:g}"
        if bad:
            failures += 1
            print(f"{const} ({path}): DIFFERS")
            print("\n".join(bad[:6]) + (f"\n  ... {len(bad) - 6} more" if len(bad) > 6 else ""))
        else:
            print(f"{const} ({path}): {len(want)} rows {status}")
    print(
        f"{len(tables)} tables, {numbers} numbers compared, {exact} identical in text; "
        + ("OK" if failures == 0 else f"{failures} table(s) FAIL")
    )
    return failures == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help=f"rewrite {MODULE.relative_to(ROOT)}")
    mode.add_argument("--check", action="store_true", help="compare with the committed tables")
    ap.add_argument("--against", nargs="+", default=[MODULE], help="files holding the committed tables")
    args = ap.parse_args()
    text, tables = generate()
    if args.check:
        sys.exit(0 if check(tables, args.against) else 1)
    if args.write:
        MODULE.write_text(text)
        print(f"wrote {MODULE.relative_to(ROOT)} ({len(tables)} tables)", file=sys.stderr)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
