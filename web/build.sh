#!/usr/bin/env bash
# Builds the browser demo into web/dist/: one static folder (wasm, JS glue, index.html, the meshes when a mesh
# directory exists) that works from any static file server with no request outside its own origin.
#
#   bash web/build.sh            # then e.g.: python3 -m http.server -d web/dist 8080
#   WEB_FEATURES=e2e-probe bash web/build.sh   # with the library's cargo features (web/e2e.sh's test probe)
#
# Needs (all installed by `bash scripts/setup`): rustup's wasm32-unknown-unknown target, wasm-bindgen-cli of the
# exact version Cargo.lock pins, wasm-opt from Debian binaryen.
# Meshes: ../shared/assets/baxter/meshes, $IMPEDANCE_LAB_MESHES or assets/baxter/meshes (first that exists).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
DIST=$ROOT/web/dist
PROFILE=web-release
# Cargo features (comma-separated); none for the shipped page. Recorded in web/dist/FEATURES for web/e2e.sh.
WEB_FEATURES=${WEB_FEATURES:-}

# Everything below (the rustup target, wasm-bindgen-cli of the exact version Cargo.lock pins, binaryen) is
# installed by `bash scripts/setup`; say so instead of failing half-way.
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
problems=()
[ "$have" = "$want" ] || problems+=("wasm-bindgen-cli $want (found '${have:-none}')")
command -v wasm-opt >/dev/null || problems+=("wasm-opt (Debian binaryen)")
[ -d "$(rustc --print sysroot)/lib/rustlib/wasm32-unknown-unknown/lib" ] || problems+=("rustup target wasm32-unknown-unknown")
if [ ${#problems[@]} -gt 0 ]; then
  echo "error: missing: ${problems[*]}; \`bash scripts/setup\` installs them" >&2
  exit 1
fi

# A cdylib for the browser only (`cargo rustc --crate-type`), so the native builds do not also link one.
echo "== cargo (wasm32-unknown-unknown, profile $PROFILE, features '${WEB_FEATURES}')"
cargo rustc --lib --target wasm32-unknown-unknown --profile "$PROFILE" --crate-type cdylib --features "$WEB_FEATURES"
WASM=$TARGET_DIR/wasm32-unknown-unknown/$PROFILE/impedance_lab.wasm
rm -rf "$DIST"
mkdir -p "$DIST"

# wasm-opt runs on rustc's module, before wasm-bindgen: Debian 12's binaryen (108) rewrites the externref table
# that wasm-bindgen adds as an `anyref` table, which browsers then refuse to fill ("WebAssembly.Table.set():
# Argument 1 is invalid for table"). Before wasm-bindgen there is no reference-typed table to damage. wasm-bindgen
# must still be able to interpret its descriptor functions in the optimised module; if it cannot, the module is
# bound unoptimised (bigger, with a warning). WASM_OPT_AFTER=/path/to/wasm-opt (binaryen >= 116, e.g. npm
# `binaryen`) runs it after wasm-bindgen instead, the order wasm-bindgen recommends.
FEATURES="--enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals \
  --enable-reference-types --enable-multivalue"   # what rustc's wasm32-unknown-unknown enables by default
# The function-name and producers sections only help a debugger or a profiler (24 KB); the page does not need them.
bindgen() {
  wasm-bindgen --target web --no-typescript --remove-name-section --remove-producers-section \
    --out-dir "$DIST" --out-name impedance_lab "$1"
}
if [ -n "${WASM_OPT_AFTER:-}" ]; then
  echo "== wasm-bindgen --target web, then $WASM_OPT_AFTER -Oz"
  bindgen "$WASM"
  # shellcheck disable=SC2086
  "$WASM_OPT_AFTER" -Oz --converge $FEATURES "$DIST/impedance_lab_bg.wasm" -o "$DIST/impedance_lab_bg.opt.wasm"
  mv "$DIST/impedance_lab_bg.opt.wasm" "$DIST/impedance_lab_bg.wasm"
else
  echo "== wasm-opt -Oz, then wasm-bindgen --target web"
  # shellcheck disable=SC2086
  wasm-opt -Oz --converge $FEATURES "$WASM" -o "$DIST/impedance_lab.opt.wasm"
  if ! bindgen "$DIST/impedance_lab.opt.wasm" 2>"$DIST/bindgen.log"; then
    echo "warning: wasm-bindgen cannot read the wasm-opt output ($(grep -m1 -i 'panicked\|error' "$DIST/bindgen.log" || true));" >&2
    echo "         binding the unoptimised module (set WASM_OPT_AFTER to a binaryen >= 116 wasm-opt)" >&2
    bindgen "$WASM"
  fi
  rm -f "$DIST/impedance_lab.opt.wasm" "$DIST/bindgen.log"
fi
cp web/index.html "$DIST/"
echo "$WEB_FEATURES" > "$DIST/FEATURES"

echo "== meshes"
mkdir -p "$DIST/meshes"
mesh_dir=""
for d in "$ROOT/../shared/assets/baxter/meshes" "${IMPEDANCE_LAB_MESHES:-}" "$ROOT/assets/baxter/meshes"; do
  if [ -n "$d" ] && [ -d "$d" ]; then mesh_dir=$d; break; fi
done
if [ -n "$mesh_dir" ]; then
  # only the listed files, checked against the committed SHA-256 list (the page checks them again)
  (cd "$mesh_dir" && sha256sum --quiet -c "$ROOT/assets/baxter/MESHES.sha256") || {
    echo "error: $mesh_dir does not match assets/baxter/MESHES.sha256" >&2; exit 1; }
  while read -r _ path; do
    path=${path#./}
    mkdir -p "$DIST/meshes/$(dirname "$path")"
    cp "$mesh_dir/$path" "$DIST/meshes/$path"
  done < <(grep -v '^#' assets/baxter/MESHES.sha256 | grep -v '^$')
  cp assets/baxter/MESHES.sha256 "$DIST/meshes/MESHES.sha256"
  echo "meshes from $mesh_dir"
else
  # an empty list tells the page "no meshes" without a 404 per file
  echo "# this build has no meshes: the page draws collision primitives" > "$DIST/meshes/MESHES.sha256"
  echo "no mesh directory: the page will draw collision primitives"
fi

echo "== fonts"
# The app's text font is fetched by the page rather than embedded in the .wasm (src/app/mod.rs text_font): copy
# the one epaint_default_fonts ships (the crate in Cargo.lock; the page checks its SHA-256).
font_crate=$(cargo metadata --format-version 1 --locked 2>/dev/null \
  | python3 -c 'import json, sys; print(next(p["manifest_path"] for p in json.load(sys.stdin)["packages"] if p["name"] == "epaint_default_fonts"))')
mkdir -p "$DIST/fonts"
cp "$(dirname "$font_crate")/fonts/Ubuntu-Light.ttf" "$DIST/fonts/Ubuntu-Light.ttf"
cp "$(dirname "$font_crate")/fonts/UFL.txt" "$DIST/fonts/UFL.txt"

echo "== robots"
# Each built-in Menagerie robot whose folder is found (the shared copies, $IMPEDANCE_LAB_ROBOTS, or the user's cache
# that `impedance-lab render --robot NAME` fills) goes into robots/<folder>/: only the files of its committed list,
# checked against it (the page checks them again), each gzip-compressed (<path>.gz; the page inflates them with the
# browser's DecompressionStream): the five robots are 61 MB as files, 14 MB compressed (Panda's OBJ meshes are
# text). robots/ROBOTS lists the robots present (for the e2e test); picking one that is absent says so on the page.
mkdir -p "$DIST/robots"
: > "$DIST/robots/ROBOTS"
cache=${XDG_CACHE_HOME:-$HOME/.cache}/impedance-lab/robots
for robot_dir in "$ROOT"/assets/robots/*/; do
  robot=$(basename "$robot_dir")
  list=$robot_dir/FILES.sha256
  # the list's first line names the Menagerie folder: "# franka_emika_panda/ of google-deepmind/…"
  folder=$(awk 'NR == 1 { sub("/$", "", $2); print $2; exit }' "$list")
  [ -n "$folder" ] || { echo "error: $list does not name its folder on its first line" >&2; exit 1; }
  src=""
  for d in "$ROOT/../shared/assets/menagerie_models" "${IMPEDANCE_LAB_ROBOTS:-}" "$cache"; do
    if [ -n "$d" ] && [ -f "$d/$folder/scene.xml" ]; then src=$d/$folder; break; fi
  done
  if [ -z "$src" ]; then echo "$robot: no folder found (the page will say so)"; continue; fi
  (cd "$src" && sha256sum --quiet -c "$list") || { echo "error: $src does not match $list" >&2; exit 1; }
  while read -r _ path; do
    mkdir -p "$DIST/robots/$folder/$(dirname "$path")"
    gzip -9 -n -c "$src/$path" > "$DIST/robots/$folder/$path.gz"
  done < <(grep -v '^#' "$list" | grep -v '^$')
  cp "$list" "$DIST/robots/$folder/FILES.sha256"
  echo "$robot" >> "$DIST/robots/ROBOTS"
  echo "$robot from $src ($(du -sk "$DIST/robots/$folder" | cut -f1) KiB compressed)"
done

size=$(stat -c %s "$DIST/impedance_lab_bg.wasm")
echo "== web/dist ready: impedance_lab_bg.wasm $size bytes ($(awk "BEGIN { printf \"%.2f\", $size / 1048576 }") MiB)"
