#!/usr/bin/env bash
# Packaging smoke test, as a user installs aemrs (`make package-smoke`; CI runs it).
#
#  1. `cargo package -p aem-core` (with its verify build): the crate carries the rooms it embeds.
#  2. `maturin sdist` and `maturin build --release --compatibility manylinux2014 --zig` (zig
#     from PyPI's ziglang links against glibc 2.17) into a temp dir: the sdist holds the six
#     room files (identical to rooms/*.toml) and LICENSE; the wheel is the one abi3 wheel
#     (cp311-abi3), tagged manylinux2014 (installable on glibc >= 2.17), with LICENSE.
#  3. Two fresh virtualenvs: `pip install` the wheel in one, the sdist (built from source) in
#     the other; in each `aemrs --version`, `aemrs rooms list`, a 2-generation `aemrs train`
#     with a rerun recording (non-empty .rrd); in the wheel's venv (no matplotlib) `--figures`
#     must stop with the one-line install hint.
#  4. The same 2-generation run with the aemrs installed in PY's environment (`make install`
#     builds it for this machine's CPU, `target-cpu=native`): its table.csv (every score in
#     full) and best.json (the best genome) must equal the portable wheel's: the results do
#     not depend on the build's target CPU.
#
# The sdist and the wheel are what goes to other machines: they are built portable, whatever
# RUSTFLAGS says (it is unset here).
#
# Environment: PY (python, default python3), CARGO_TARGET_DIR (shared by every build, the pip
# build of the sdist included, so that the dependencies compile once; default: the
# workspace's target/), KEEP=1 keeps the temp dir.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=$(command -v "${PY:-python3}") # by its path: PATH gets the tools venv below
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}
export PIP_DISABLE_PIP_VERSION_CHECK=1 PYTHONNOUSERSITE=1
unset PYTHONPATH VIRTUAL_ENV RUSTFLAGS CARGO_ENCODED_RUSTFLAGS

WORK=$(mktemp -d "${TMPDIR:-/tmp}/aemrs-package-smoke.XXXXXX")
START=$SECONDS
cleanup() {
    local rc=$?
    if [[ $rc -ne 0 || ${KEEP:-0} == 1 ]]; then
        echo "package-smoke: files kept in $WORK" >&2
    else
        rm -rf "$WORK"
    fi
}
trap cleanup EXIT

step() { printf '\n== package-smoke [%3ds] %s\n' "$((SECONDS - START))" "$*"; }
fail() {
    echo "package-smoke: FAILED: $*" >&2
    exit 1
}
# run LOG CMD...: run quietly into LOG, show its tail on failure.
run() {
    local log=$1
    shift
    if ! "$@" >"$log" 2>&1; then
        tail -n 40 "$log" >&2
        fail "$* (log: $log)"
    fi
}

step "cargo package -p aem-core (CARGO_TARGET_DIR=$CARGO_TARGET_DIR)"
cargo package -p aem-core --allow-dirty --list >"$WORK/crate-files.txt"
ROOM_FILES=(room{1..6}.toml paper/room{1..6}.toml)  # every bundled set's files
for r in "${ROOM_FILES[@]}"; do
    grep -qx "rooms/$r" "$WORK/crate-files.txt" || fail "aem-core package lacks rooms/$r"
done
run "$WORK/cargo-package.log" cargo package -p aem-core --allow-dirty
tail -n 3 "$WORK/cargo-package.log"

step "maturin, ziglang (build tool venv)"
"$PY" -m venv "$WORK/tools"
# The same maturin range as pyproject's build-system, which pip uses for the sdist; zig
# (ziglang) links the wheel against an old glibc for the manylinux2014 tag.
run "$WORK/tools.log" "$WORK/tools/bin/pip" install 'maturin>=1.8,<2' ziglang
MATURIN=$WORK/tools/bin/maturin
export PATH=$WORK/tools/bin:$PATH # maturin --zig runs `python -m ziglang` from the tools venv
"$MATURIN" --version
echo "zig $("$WORK/tools/bin/python" -m ziglang version)"

step "maturin sdist"
run "$WORK/sdist.log" "$MATURIN" sdist --out "$WORK/dist"
SDISTS=("$WORK"/dist/aemrs-*.tar.gz)
[[ ${#SDISTS[@]} == 1 && -f ${SDISTS[0]} ]] || fail "expected one sdist, got: ${SDISTS[*]}"
SDIST=${SDISTS[0]}
BASE=$(basename "$SDIST" .tar.gz)
mkdir "$WORK/unpacked"
tar -xzf "$SDIST" -C "$WORK/unpacked"
for r in "${ROOM_FILES[@]}"; do
    f=$WORK/unpacked/$BASE/crates/aem-core/rooms/$r
    [[ -f $f && ! -L $f ]] || fail "sdist lacks crates/aem-core/rooms/$r as a file"
    cmp -s "$f" "rooms/$r" || fail "sdist's $r differs from rooms/$r"
done
cmp -s "$WORK/unpacked/$BASE/LICENSE" LICENSE || fail "sdist lacks LICENSE (or it differs)"
echo "$(basename "$SDIST"): $(tar -tzf "$SDIST" | wc -l) files, every set's rooms and LICENSE included"

step "maturin build --release --compatibility manylinux2014 --zig"
run "$WORK/wheel.log" "$MATURIN" build --release --compatibility manylinux2014 --zig \
    --out "$WORK/wheels"
WHEELS=("$WORK"/wheels/*.whl)
[[ ${#WHEELS[@]} == 1 && -f ${WHEELS[0]} ]] || fail "expected one wheel, got: ${WHEELS[*]}"
WHEEL=${WHEELS[0]}
[[ $(basename "$WHEEL") == aemrs-*-cp311-abi3-*.whl ]] || fail "not a cp311-abi3 wheel: $WHEEL"
# the platform tags: manylinux2014_<arch> and its alias manylinux_2_17_<arch> (glibc 2.17 on)
PLATFORMS=$(basename "$WHEEL" .whl)
PLATFORMS=${PLATFORMS##*-}
[[ .$PLATFORMS. =~ \.manylinux2014_[a-z0-9_]+\. && .$PLATFORMS. =~ \.manylinux_2_17_[a-z0-9_]+\. ]] ||
    fail "not a manylinux2014 wheel: $(basename "$WHEEL")"
"$PY" - "$WHEEL" <<'PYEOF' || fail "the wheel lacks LICENSE (or it differs)"
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
found = [n for n in names if n.split("/")[0].endswith(".dist-info") and n.endswith("/LICENSE")]
sys.exit(not found or zipfile.ZipFile(sys.argv[1]).read(found[0]) != open("LICENSE", "rb").read())
PYEOF
echo "$(basename "$WHEEL"), LICENSE included"

# smoke KIND ARTIFACT: a fresh venv, `pip install ARTIFACT`, then the user's commands.
smoke() {
    local kind=$1 artifact=$2
    local venv=$WORK/venv-$kind out=$WORK/$kind
    step "$kind: fresh venv, pip install $(basename "$artifact")"
    "$PY" -m venv "$venv"
    mkdir -p "$out"
    if [[ $kind == sdist ]]; then
        # The sdist's files carry maturin's fixed old mtime and cargo hashes path crates by
        # their place in the workspace, so with the shared target dir cargo would take the
        # wheel's aem-core / aem-py as fresh and not compile the sdist's sources. Drop those
        # two (the dependencies stay compiled) so that the sdist's own sources are built.
        cargo clean -q -p aem-core -p aem-py --release
    fi
    run "$out/pip.log" "$venv/bin/pip" install -v "$artifact"
    if [[ $kind == sdist ]]; then
        grep -q "Compiling aem-core" "$out/pip.log" || fail "pip did not compile the sdist"
        # pip caches the wheel it built from this one-off sdist path: leave no such litter
        sed -n 's/^ *Stored in directory: //p' "$out/pip.log" | while read -r dir; do
            if [[ $dir == */wheels/* ]]; then rm -rf -- "$dir"; fi
        done
    fi
    (
        cd "$out" # away from the checkout: only the installed package can be imported
        export PATH=$venv/bin:$PATH
        step "$kind: aemrs --version, rooms list"
        python -c 'import aemrs, sys; f = aemrs.__file__; print(f); sys.exit(not f.startswith(sys.prefix))' ||
            fail "$kind: aemrs imported from outside the venv"
        version=$(aemrs --version)
        echo "$version"
        [[ $version == *"${BASE#aemrs-}"* ]] || fail "$kind: aemrs --version is not ${BASE#aemrs-}"
        aemrs rooms list | tee rooms.txt
        [[ $(grep -cE '^(structured|paper):[1-6] ' rooms.txt) == 12 ]] ||
            fail "$kind: aemrs rooms list lacks the 12 rooms of the two sets"
        # the study's prose ships as package data (Jinja2 templates), not only the .py files
        python -c 'from aemrs.experiments import report as r; [r.ENV.get_template(t) for t in ("fidelity.md.j2", "fidelity_conclusion.md.j2", "growth.md.j2")]' ||
            fail "$kind: the fidelity templates are not installed"
        step "$kind: aemrs train (2 generations) --rerun out.rrd"
        aemrs train --case 2 --generations 2 --population 20 --elites 2 --partners 3 \
            --steps 100 --test-trials 2 --quiet --out run --rerun out.rrd
        [[ -s out.rrd ]] || fail "$kind: out.rrd is missing or empty"
        [[ -s run/best.json && -s run/table.md ]] || fail "$kind: run/best.json or table.md missing"
        run rrd-verify.log rerun rrd verify out.rrd # the venv's rerun (rerun-sdk) loads it
        echo "out.rrd: $(wc -c <out.rrd) bytes, rerun rrd verify passed"
        if [[ $kind == wheel ]]; then
            step "$kind: --figures without matplotlib gives a one-line hint"
            ! python -c 'import matplotlib' 2>/dev/null || fail "matplotlib is installed: not a clean venv"
            rc=0
            aemrs train --case 2 --generations 1 --population 10 --elites 2 --partners 3 \
                --steps 50 --test-trials 1 --quiet --out run-fig --figures 2>fig.err >/dev/null || rc=$?
            cat fig.err
            [[ $rc == 2 ]] || fail "--figures without matplotlib: exit status $rc, expected 2"
            [[ $(grep -c '^Error:' fig.err) == 1 ]] && grep -q "aemrs\[figures\]" fig.err ||
                fail "--figures without matplotlib: no one-line 'Error: ... aemrs[figures]' hint"
            ! grep -q Traceback fig.err || fail "--figures without matplotlib: a traceback"
        fi
    )
}

smoke wheel "$WHEEL"
smoke sdist "$SDIST"
cmp "$WORK/wheel/run/table.md" "$WORK/sdist/run/table.md" ||
    fail "the wheel's and the sdist's runs differ (same seed and settings)"
echo "the wheel's and the sdist's runs agree (table.md)"

step "the installed aemrs (built for this CPU): the same run"
"$PY" -c 'import aemrs' || fail "no aemrs in $PY's environment (make install builds it)"
mkdir "$WORK/installed"
(
    cd "$WORK/installed"
    "$PY" -c 'import sys; from aemrs.cli.main import main; sys.argv[0] = "aemrs"; main()' \
        train --case 2 --generations 2 --population 20 --elites 2 --partners 3 \
        --steps 100 --test-trials 2 --quiet --out run
)
for f in table.csv best.json; do
    cmp "$WORK/wheel/run/$f" "$WORK/installed/run/$f" ||
        fail "the installed build's $f differs from the portable wheel's (same seed and settings)"
done
echo "the installed build's run agrees with the portable wheel's (table.csv, best.json)"

step "passed in $((SECONDS - START)) s"
