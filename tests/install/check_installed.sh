#!/usr/bin/env bash
# Checks an installed odraz (PREFIX/bin/odraz with PREFIX/share/odraz) from a
# working folder of its own: it renders the default scene, draws a
# `bsdf --plot` PNG, runs `study --quick` and plots it with the command it
# prints. Nothing may come from anywhere but PREFIX:
#  - PREFIX/share/odraz holds no symbolic links (the build tree's data folder
#    is links into the source tree);
#  - the default scene that rendered is PREFIX's (the odraz:scene attribute);
#  - the study's plot command names PREFIX's script;
#  - with PREFIX's plot scripts taken away, `bsdf --plot` fails naming PREFIX
#    (so no other copy was within reach); they are put back after.
# usage: check_installed.sh PREFIX WORK_DIR   (WORK_DIR is made and removed)
# Used by relocated_install.sh (CTest install.relocated_prefix) and, for the
# Debian package, by hand: check_installed.sh /usr /tmp/odraz-check.
set -euo pipefail
prefix=$(cd "$1" && pwd)
work=$2
fail() { echo "check_installed: FAIL: $*" >&2; exit 1; }
data=$prefix/share/odraz
odraz=$prefix/bin/odraz
[ -x "$odraz" ] || fail "no executable $odraz"
links=$(find "$data" -type l | head -5)
[ -z "$links" ] || fail "the installed data holds symbolic links: $links"

rm -rf "$work"
mkdir -p "$work"
cd "$work"
unset ODRAZ_DATA_DIR

# The default scene, from PREFIX.
"$odraz" render --spp 2 --width 32 -o default.exr --quiet
[ -s default.exr ] || fail "no default.exr"
scene_attr=$(iinfo -v default.exr | sed -n 's/^ *odraz:scene: "\(.*\)"$/\1/p')
[ "$scene_attr" = "$data/scenes/cornell-box.gltf" ] ||
  fail "the default scene came from '$scene_attr', not $data"

# A goniometric plot through the installed script (matplotlib).
"$odraz" bsdf ward --alpha-x 0.2 --alpha-y 0.2 --plot ward.png >/dev/null
[ -s ward.png ] || fail "no ward.png"

# A quick study and its plot, with the command the study prints.
"$odraz" study builtin:cornell --quick --out study 2>study.log >/dev/null
plot_cmd=$(sed -n 's/.*; plot with \(.*\)$/\1/p' study.log)
case $plot_cmd in
  *"$data/scripts/plot_study.py"*) ;;
  *) fail "the study's plot command does not name $data: '$plot_cmd'" ;;
esac
eval "$plot_cmd" >/dev/null
ls study/*.png >/dev/null 2>&1 || fail "the study plot wrote no PNG"

# Without PREFIX's scripts, nothing else is found.
mv "$data/scripts" "$work/scripts-away"
restore() { [ -d "$work/scripts-away" ] && mv "$work/scripts-away" "$data/scripts"; }
trap restore EXIT
if "$odraz" bsdf ward --plot again.png >/dev/null 2>err.txt; then
  fail "bsdf --plot worked without the installed plot script (it reached another copy)"
fi
grep -q "$data" err.txt || fail "the message does not name $data: $(cat err.txt)"
restore
trap - EXIT
cd /
rm -rf "$work"
echo "check_installed: PASS ($prefix)"
