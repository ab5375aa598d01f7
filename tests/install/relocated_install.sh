#!/usr/bin/env bash
# The installed odraz stands alone: install the build tree into a prefix,
# move the prefix, then check_installed.sh on the moved prefix from another
# working folder (default scene, bsdf --plot, study --quick and its plot, and
# nothing reached outside the moved prefix).
# usage: relocated_install.sh BUILD_DIR WORK_DIR
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
mv "$work/prefix" "$work/moved"
"$here/check_installed.sh" "$work/moved" "$work/elsewhere"
rm -rf "$work"
