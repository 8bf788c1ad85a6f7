#!/usr/bin/env bash
# An installed peabody, used as a newcomer would, outside the source tree:
#
#   install_test.sh CMAKE BUILD_DIR DATA_DIR
#
# installs BUILD_DIR with `cmake --install --prefix` into a temporary
# folder, then, from another temporary folder holding only the scene of
# DATA_DIR:
#  - `peabody check` and `peabody render` (PNG and EXR) of that scene work;
#  - `check` loads no image, colour or ray-tracing library (LD_DEBUG=libs
#    lists what the dynamic loader opens), while `render` does load them,
#    so the first check cannot pass by seeing nothing;
#  - the man page (gzipped, section 1) and the bash completion are installed,
#    and the completion completes a subcommand and a flag's choices;
#  - an executable copied away from its image module still runs `check`, and
#    `render` says the module is missing (exit 1) instead of crashing; beside
#    a module of another version, `render` refuses it (exit 1).
set -uo pipefail
cmake=${1:?usage: install_test.sh CMAKE BUILD_DIR DATA_DIR}
build=${2:?}
data=${3:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$cmake" --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" 2>&1 ||
    { cat "$tmp/install.log"; echo "FAIL: cmake --install"; exit 1; }
peabody=$tmp/prefix/bin/peabody
[[ -x $peabody ]] || { echo "FAIL: no $peabody after install"; exit 1; }

mkdir "$tmp/work" && cp "$data"/scene.env "$data"/box.pss "$tmp/work/"
cd "$tmp/work" || exit 1

"$peabody" check scene.env >check.out 2>&1 || fail "check of the scene: $(cat check.out)"
grep -q '^scene.env: 2 figures, 2 segments, 0 joints, 1 psurf, 0 motions; 0 errors, 0 warnings$' check.out ||
    fail "check summary: $(cat check.out)"
"$peabody" render scene.env -o out/scene.png -o out/scene.exr --res 32x18 --spp 1 -q >render.out 2>&1 ||
    fail "render: $(cat render.out)"
for f in out/scene.png out/scene.exr; do [[ -s $f ]] || fail "render wrote no $f"; done

# Shared objects the loader opens; the image stack must appear for render only.
image_libs='libembree3|libOpenImageIO|libOpenColorIO|libOpenEXR|libtbb|peabody-imaging'
LD_DEBUG=libs "$peabody" check scene.env >/dev/null 2>ld_check.out
LD_DEBUG=libs "$peabody" --version >/dev/null 2>ld_version.out
LD_DEBUG=libs "$peabody" render scene.env -o out/again.png --res 8x8 --spp 1 -q >/dev/null 2>ld_render.out
opened() { grep 'calling init:' "$1" | grep -Eo "$image_libs" | sort -u | tr '\n' ' '; }
[[ -z $(opened ld_check.out) ]] || fail "check loads $(opened ld_check.out)"
[[ -z $(opened ld_version.out) ]] || fail "--version loads $(opened ld_version.out)"
for lib in libembree3 libOpenImageIO libOpenColorIO peabody-imaging; do
    grep 'calling init:' ld_render.out | grep -q "$lib" || fail "render does not load $lib (is LD_DEBUG working?)"
done

man=$tmp/prefix/share/man/man1/peabody.1.gz
[[ -s $man ]] || fail "no man page $man"
# Not `zcat | grep -q`: grep's early exit would fail zcat under pipefail.
[[ $(zcat "$man" 2>/dev/null | grep -c '^\.TH PEABODY 1 ') == 1 ]] || fail "the man page is not peabody(1)"
completion=$tmp/prefix/share/bash-completion/completions/peabody
if [[ -s $completion ]]; then
    got=$(bash -c 'source "$1"; COMP_WORDS=(peabody ren); COMP_CWORD=1; _peabody; echo "${COMPREPLY[*]}"' _ "$completion")
    [[ $got == render ]] || fail "completion of 'peabody ren' gave '$got'"
    got=$(bash -c 'source "$1"; COMP_WORDS=(peabody render s.env --falloff ""); COMP_CWORD=4; _peabody; echo "${COMPREPLY[*]}"' _ "$completion")
    [[ $got == "none inverse-square" ]] || fail "completion of 'render --falloff' gave '$got'"
    got=$(bash -c 'source "$1"; COMP_WORDS=(peabody completion ""); COMP_CWORD=2; _peabody; echo "${COMPREPLY[*]}"' _ "$completion")
    [[ $got == bash ]] || fail "completion of 'peabody completion' gave '$got'"
else
    fail "no bash completion $completion"
fi
[[ -d $tmp/prefix/share/peabody/scenes && -s $tmp/prefix/share/peabody/scenes/default.env ]] ||
    fail "the shipped scenes are not installed"

# expect_refused NAME WHAT PATTERN: render with alone/peabody exits 1, says
# a line matching PATTERN (grep -E) and writes no out/NAME.png.
expect_refused() {
    alone/peabody render scene.env -o "out/$1.png" --res 8x8 >"$1.out" 2>&1
    local rc=$?
    [[ $rc -eq 1 ]] || fail "render $2 exited $rc, not 1"
    grep -qE "$3" "$1.out" || fail "render $2 said: $(cat "$1.out")"
    [[ ! -e out/$1.png ]] || fail "render $2 wrote an image"
}

mkdir alone && cp "$peabody" alone/
alone/peabody check scene.env >/dev/null 2>&1 || fail "a lone executable cannot check"
expect_refused lone "without the module" \
    '^peabody: error: the image module \(peabody-imaging\.so\) is missing; looked for '

# A module from another version beside the executable is refused, not called
# with options of another layout.
cat > foreign.cpp <<'CPP'
struct Table { const char* version; unsigned long layout; void* commands[5]; };
static const Table table{"0.0.0", 0, {}};
extern "C" const Table* peabody_imaging_commands() { return &table; }
CPP
if c++ -shared -fPIC foreign.cpp -o alone/peabody-imaging.so 2>foreign.err; then
    expect_refused foreign "with a foreign module" \
        '^peabody: error: the image module .*alone/peabody-imaging\.so is not from this build of peabody .* \(it is from peabody 0\.0\.0\); reinstall peabody$'
else
    fail "cannot compile the foreign module: $(cat foreign.err)"
fi

# A module cut short (a copy that stopped) is refused with a reason, not a
# SIGBUS inside the dynamic loader.
head -c 100000 "$tmp"/prefix/lib*/peabody/peabody-imaging.so > alone/peabody-imaging.so
expect_refused cut "with a module cut short" \
    '^peabody: error: cannot load the image module .*alone/peabody-imaging\.so: it is cut short: 100000 bytes, where its contents reach byte [0-9]+; reinstall peabody$'

# Without its module, render still shows what is wrong with the scene it
# read meanwhile, before the module's error.
rm alone/peabody-imaging.so
printf 'figure {\n' > broken.env
alone/peabody render broken.env -o out/broken.png >broken.out 2>&1
rc=$?
[[ $rc -eq 1 ]] || fail "render of a broken scene without the module exited $rc, not 1"
grep -q '^broken.env:1:' broken.out || fail "render without the module hid the scene's errors: $(cat broken.out)"
grep -q '^peabody: error: the image module (peabody-imaging.so) is missing' broken.out ||
    fail "render of a broken scene without the module said: $(cat broken.out)"

if ((failures)); then exit 1; fi
echo PASS
