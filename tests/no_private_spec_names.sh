#!/bin/sh
# Fails when a file of the source tree names the project's private
# specification notes: every convention and decision is explained in the
# project's own docs (docs/conventions.md), and the code and docs point there.
#
#   no_private_spec_names.sh SOURCE_DIR
#
# In a git checkout it searches the tracked files (git grep); otherwise (a
# tarball, or git refusing the folder) every file under SOURCE_DIR except
# .git and build folders (build*, as .gitignore has them).
set -u
src=${1:?usage: no_private_spec_names.sh SOURCE_DIR}
cd "$src" || exit 2

# Written in two parts so that this file does not name it itself.
name="NOTES"".md"

hits=""
searched=""
top=$(git rev-parse --show-toplevel 2>/dev/null) || top=""
if [ -n "$top" ] && [ "$(cd "$top" && pwd -P)" = "$(pwd -P)" ]; then
    hits=$(git grep -l -F -e "$name" -- .)
    status=$?
    # 0: found, 1: nothing found; anything else: git failed, fall back.
    if [ "$status" -le 1 ]; then searched="tracked files (git grep)"; fi
fi
if [ -z "$searched" ]; then
    hits=$(grep -r -l -F --exclude-dir=.git --exclude-dir='build*' -e "$name" . 2>/dev/null)
    status=$?
    if [ "$status" -gt 1 ]; then
        echo "error: grep failed ($status) searching $src" >&2
        exit 2
    fi
    searched="every file outside .git and build* (grep -r)"
fi

if [ -n "$hits" ]; then
    echo "These files name $name, which users never see; point at docs/conventions.md instead:"
    echo "$hits" | sed 's/^/  /'
    exit 1
fi
echo "no file names $name ($searched in $(pwd -P))"
